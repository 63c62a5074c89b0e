// The viewer page: the template (lib/gbsp/viz/html/viewer.html) with the style, the script and
// the level's tables put in (the binary sections deflated, then base64). The three files are embedded when the library
// is built (html/embed.cmake writes viewer_assets.h).
#include <zlib.h>

#include <stdexcept>
#include <string_view>

#include "gbsp/viz/html_viewer.h"
#include "gbsp/viz/viz_common.h"
#include "viewer_assets.h"

namespace gbsp {

namespace {

std::string_view asset(const unsigned char* bytes, size_t size) { return {reinterpret_cast<const char*>(bytes), size}; }

// JSON inside a <script> element: '<' never appears as itself (JSON has it only inside
// strings, where \u003c reads back the same), so no "</script>" can close the element early.
std::string scriptSafeJson(std::string_view json) {
  std::string out;
  out.reserve(json.size());
  for (const char c : json) {
    if (c == '<')
      out += "\\u003c";
    else
      out += c;
  }
  return out;
}

// The template with each marker @@GBSP_NAME@@ replaced by parts(NAME), in one pass over the
// template alone (so a marker's text inside what was put in stays as it is).
template <typename Parts>
std::string fillTemplate(std::string_view templateText, const Parts& parts) {
  static constexpr std::string_view kOpen = "@@GBSP_", kClose = "@@";
  std::string page;
  size_t at = 0;
  for (;;) {
    const size_t open = templateText.find(kOpen, at);
    const size_t close = open == std::string_view::npos ? open : templateText.find(kClose, open + kOpen.size());
    if (close == std::string_view::npos) break;
    page += templateText.substr(at, open - at);
    page += parts(templateText.substr(open + kOpen.size(), close - open - kOpen.size()));
    at = close + kClose.size();
  }
  page += templateText.substr(at);
  return page;
}

}  // namespace

std::vector<uint8_t> zlibCompress(std::span<const uint8_t> bytes) {
  uLongf size = compressBound(uLong(bytes.size()));
  std::vector<uint8_t> out(size);
  if (compress2(out.data(), &size, bytes.data(), uLong(bytes.size()), 6) != Z_OK) {
    throw std::runtime_error("zlib could not compress the viewer page's tables");
  }
  out.resize(size);
  return out;
}

std::string base64Encode(std::span<const uint8_t> bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const uint32_t v = uint32_t(bytes[i]) << 16 | uint32_t(bytes[i + 1]) << 8 | bytes[i + 2];
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const uint32_t v = uint32_t(bytes[i]) << 16 | (two ? uint32_t(bytes[i + 1]) << 8 : 0u);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += two ? kAlphabet[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

std::string viewerHtml(const ViewerInput& input) {
  const ViewerTables tables = viewerTables(input);
  const std::string title = viz_detail::xmlText(input.title), meta = scriptSafeJson(tables.meta),
                    data = base64Encode(zlibCompress(tables.data));
  const std::string_view style = asset(viewer_assets::kStyle, sizeof viewer_assets::kStyle),
                         script = asset(viewer_assets::kScript, sizeof viewer_assets::kScript);
  return fillTemplate(asset(viewer_assets::kTemplate, sizeof viewer_assets::kTemplate),
                      [&](std::string_view name) -> std::string_view {
                        if (name == "TITLE") return title;
                        if (name == "CSS") return style;
                        if (name == "META") return meta;
                        if (name == "DATA") return data;
                        if (name == "JS") return script;
                        return {};
                      });
}

}  // namespace gbsp

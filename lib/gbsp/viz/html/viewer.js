// The gbsp level viewer (docs/viewer.md). Everything it shows comes from the two data elements
// of this page: #gbsp-meta (JSON: names, entities, models, where each table lies) and #gbsp-data
// (base64 of the zlib stream of the tables, little-endian typed arrays). It fetches nothing and
// draws only when something changed (a key held, a drag, a step of the draw order playing): a
// page left open does no work.
'use strict';
(() => {
  const timings = {script: performance.now()};
  const kLeafBit = 0x80000000;
  const kNoRow = 0xffffffff;
  const kTextureWidth = 4096;  // polygons per row of the per-polygon textures
  const kBackground = [0.105, 0.114, 0.133];
  const kStateShown = 255, kStateDimmed = 96, kStateCulled = 0;
  const kFlagHidden = 1, kFlagFacedOutside = 2, kModelShift = 2;
  const kLeakColour = [255, 0, 0, 255];  // no lit surface is pure red: the tests look for it
  const kFieldOfView = 70;               // degrees, vertical

  const failure = (message) => {
    const box = document.getElementById('failure');
    box.textContent = message;
    box.hidden = false;
  };

  // The tables: base64 of their zlib stream, inflated by the browser.
  const inflate = async () => {
    const text = document.getElementById('gbsp-data').textContent.trim();
    let packed;
    if (typeof Uint8Array.fromBase64 === 'function') {
      packed = Uint8Array.fromBase64(text);
    } else {
      const binary = atob(text);
      packed = new Uint8Array(binary.length);
      for (let i = 0; i < binary.length; ++i) packed[i] = binary.charCodeAt(i);
    }
    if (typeof DecompressionStream !== 'function') {
      throw new Error('This page needs a browser with DecompressionStream (Chrome 80, Firefox 113, Safari 16.4 or newer).');
    }
    const stream = new Blob([packed]).stream().pipeThrough(new DecompressionStream('deflate'));
    return new Uint8Array(await new Response(stream).arrayBuffer());
  };

  // Resolves to window.gbspViewer once the first frame is drawn.
  window.gbspViewerReady = inflate().then(run).catch((error) => {
    failure(String((error && error.message) || error));
    throw error;
  });

  function run(bytes) {
    timings.decoded = performance.now();

    // ---- the data ----------------------------------------------------------------------------

    const meta = JSON.parse(document.getElementById('gbsp-meta').textContent);
    const table = (name) => {
      const section = meta.sections[name];
      const Type = {u8: Uint8Array, u32: Uint32Array, f32: Float32Array, f64: Float64Array}[section.type];
      return new Type(bytes.buffer, bytes.byteOffset + section.offset, section.count);
    };
    const vertices = table('vertices');
    const polygons = table('polygons');  // 6 per polygon: first vertex, count, source, node, index, model word
    const sources = table('sources');    // 2 per source polygon: brush, material
    const sourceNormals = table('source_normals');
    // 1 per source polygon: bit 0, drawn from both sides (kDrawnBothSides: a liquid's surface,
    // _mirrorinside); absent from pages written before it.
    const sourceFlags = meta.sections.source_flags ? table('source_flags') : new Uint8Array(sources.length / 2);
    const kSourceBothSides = 1;
    const brushContents = table('brush_contents');
    const nodes = table('nodes');  // 6 per node: plane, back, front, first fragment, same count, opposite count
    const planes = table('planes');
    const leafContents = table('leaf_contents');
    const leafFlags = table('leaf_flags');
    const facedStart = table('faced_start');
    const facedLeaves = table('faced_leaves');
    const pvsRowOfLeaf = table('pvs_row_of_leaf');
    const pvsColumns = table('pvs_columns');
    const pvsRows = table('pvs_rows');
    const portals = table('portals');  // 4 per portal: vertex count, model, cell 0, cell 1
    const portalVertices = table('portal_vertices');
    const modelLeafStart = table('model_leaf_start');
    const modelLeafContents = table('model_leaf_contents');

    const polygonCount = polygons.length / 6;
    const nodeCount = nodes.length / 6;
    const leafCount = leafContents.length;
    const portalCount = portals.length / 4;
    const portalFirst = new Uint32Array(portalCount + 1);
    for (let q = 0; q < portalCount; ++q) portalFirst[q + 1] = portalFirst[q] + portals[q * 4];
    const models = meta.models;
    const world = models[0];
    const worldDrawn = world.drawn;
    const hasPvs = pvsRowOfLeaf.length === leafCount && leafCount > 0 && !!meta.pvs;
    const contents = meta.contents;
    // A sealed level (its outside flagged): back faces are culled, so that from outside one sees
    // into it; in an open one (walls seen from both sides) they are drawn, dark red.
    const sealed = leafFlags.some((f) => f & 1);

    const polygonModel = (p) => polygons[p * 6 + 5] >>> kModelShift;
    const polygonHidden = (p) => (polygons[p * 6 + 5] & kFlagHidden) !== 0;
    const sourceBrush = (s) => sources[s * 2];
    const sourceMaterial = (s) => sources[s * 2 + 1];
    const polygonContents = (p) => brushContents[sourceBrush(polygons[p * 6 + 2])];
    const contentsName = (c) => (c < contents.length ? contents[c].name : 'unknown');

    // The level's size sets the near plane, the eye height and the speeds: a Quake level is
    // thousands of units across, a test map a few.
    const bounds = world.bounds || models.find((m) => m.bounds)?.bounds || [[-64, -64, -64], [64, 64, 64]];
    const diagonal = Math.max(1e-3, Math.hypot(bounds[1][0] - bounds[0][0], bounds[1][1] - bounds[0][1],
                                               bounds[1][2] - bounds[0][2]));
    const near = Math.min(1, diagonal / 1000);
    const far = Math.max(100 * near, 3 * diagonal);
    const eyeHeight = Math.min(22, diagonal / 100);  // a Quake player's eyes are 22 units above his origin

    // ---- the tree: the camera's leaf, the draw order --------------------------------------------

    const planeDistance = (plane, p) =>
      planes[plane * 4] * p[0] + planes[plane * 4 + 1] * p[1] + planes[plane * 4 + 2] * p[2] - planes[plane * 4 + 3];

    // The leaf holding p (on a plane: its front side), as the point query finds it.
    const leafAt = (p) => {
      let child = nodeCount ? 0 : kLeafBit;
      while (child < kLeafBit) {
        const n = child * 6;
        child = planeDistance(nodes[n], p) >= 0 ? nodes[n + 2] : nodes[n + 1];
      }
      return child - kLeafBit;
    };

    // The world's drawn fragments back to front from `eye`: at each node with the eye in front
    // of the plane, the back subtree, the node's fragments (those facing away first), then the
    // front subtree; with the eye behind or on it, the reverse (lib/gbsp/bsp/traverse.h).
    const drawOrder = (eye) => {
      const out = [];
      if (!nodeCount) return out;
      const stack = [];
      let current = 0;
      for (;;) {
        while (current < kLeafBit) {
          const n = current * 6;
          const farIsBack = planeDistance(nodes[n], eye) > 0;
          stack.push(current, farIsBack);
          current = farIsBack ? nodes[n + 1] : nodes[n + 2];
        }
        if (!stack.length) break;
        const farIsBack = stack.pop();
        const n = stack.pop() * 6;
        const first = nodes[n + 3], same = nodes[n + 4], opposite = nodes[n + 5];
        if (farIsBack) {
          for (let f = first + same; f < first + same + opposite; ++f) out.push(f);
          for (let f = first; f < first + same; ++f) out.push(f);
        } else {
          for (let f = first; f < first + same + opposite; ++f) out.push(f);
        }
        current = farIsBack ? nodes[n + 2] : nodes[n + 1];
      }
      return out;
    };

    // ---- the PVS --------------------------------------------------------------------------------

    // The leaves leaf `leaf` sees (its row decoded), or null for a leaf without a row.
    const visibleLeaves = (leaf) => {
      if (!hasPvs || leaf >= leafCount || pvsRowOfLeaf[leaf] === kNoRow) return null;
      const at = pvsRowOfLeaf[leaf] * meta.pvs.row_bytes;
      const out = [];
      for (let c = 0; c < pvsColumns.length; ++c) {
        if (pvsRows[at + (c >> 3)] & (1 << (c & 7))) out.push(pvsColumns[c]);
      }
      return out;
    };
    let leavesWithRow = 0;
    if (hasPvs) for (let l = 0; l < leafCount; ++l) leavesWithRow += pvsRowOfLeaf[l] !== kNoRow ? 1 : 0;

    // ---- colours --------------------------------------------------------------------------------

    const hsl = (h, s, l) => {
      const a = s * Math.min(l, 1 - l);
      const f = (n) => {
        const k = (n + h / 30) % 12;
        return l - a * Math.max(-1, Math.min(k - 3, 9 - k, 1));
      };
      return [f(0), f(8), f(4)];
    };
    // A stable colour per name: FNV-1a of its UTF-16 code units picks hue, saturation, lightness.
    const nameColour = (name) => {
      let h = 0x811c9dc5;
      for (let i = 0; i < name.length; ++i) h = Math.imul(h ^ name.charCodeAt(i), 0x01000193) >>> 0;
      return hsl(h % 360, 0.35 + ((h >>> 9) % 30) / 100, 0.42 + ((h >>> 17) % 24) / 100);
    };
    const hexColour = (hex) => [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16) / 255);
    const materialColours = meta.materials.map(nameColour);
    const contentsColours = contents.map((c) => hexColour(c.colour));
    const noMaterial = [0.6, 0.6, 0.6];
    const kHiddenOutside = [0.95, 0.2, 0.85], kHiddenOpaque = [0.95, 0.55, 0.15];

    const polygonColour = (p, mode) => {
      const source = polygons[p * 6 + 2];
      let rgb;
      if (mode === 'contents') {
        rgb = contentsColours[brushContents[sourceBrush(source)]] || noMaterial;
      } else if (mode === 'brush') {
        rgb = hsl((sourceBrush(source) * 137.50776405) % 360, 0.55, 0.55);
      } else {
        const m = sourceMaterial(source);
        rgb = m < materialColours.length ? materialColours[m] : noMaterial;
      }
      const flags = polygons[p * 6 + 5];
      if (flags & kFlagHidden) {
        // Hidden fragments: magenta where the void faced them, orange where only solids did.
        const tint = flags & kFlagFacedOutside ? kHiddenOutside : kHiddenOpaque;
        rgb = [0, 1, 2].map((i) => 0.35 * rgb[i] + 0.65 * tint[i]);
      }
      return rgb;
    };

    // ---- WebGL ----------------------------------------------------------------------------------

    const canvas = document.getElementById('view');
    const gl = canvas.getContext('webgl2', {antialias: false, preserveDrawingBuffer: true, depth: true});
    if (!gl) {
      failure('This page needs WebGL 2, which this browser does not offer.');
      return undefined;
    }

    const compile = (vertexSource, fragmentSource) => {
      const program = gl.createProgram();
      for (const [type, text] of [[gl.VERTEX_SHADER, vertexSource], [gl.FRAGMENT_SHADER, fragmentSource]]) {
        const shader = gl.createShader(type);
        gl.shaderSource(shader, text);
        gl.compileShader(shader);
        if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw new Error('shader: ' + gl.getShaderInfoLog(shader));
        gl.attachShader(program, shader);
      }
      gl.linkProgram(program);
      if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error('program: ' + gl.getProgramInfoLog(program));
      const uniforms = {};
      const count = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS);
      for (let i = 0; i < count; ++i) {
        const name = gl.getActiveUniform(program, i).name;
        uniforms[name] = gl.getUniformLocation(program, name);
      }
      return {program, uniforms};
    };

    const polygonVertexShader = `#version 300 es
layout(location = 0) in vec3 aPosition;
layout(location = 1) in uint aPolygon;
uniform mat4 uViewProjection;
flat out uint vPolygon;
void main() {
  gl_Position = uViewProjection * vec4(aPosition, 1.0);
  vPolygon = aPolygon;
}`;
    // The polygons' fragment shader: colour by the per-polygon textures, lit by its plane's
    // normal; or its id (id + 1 in RGB) for picking and the tests. With planeDepth, the depth is
    // the eye-space distance, linear over [near, far], where the pixel's ray meets the polygon's
    // plane (the node's, for the world's), not interpolated from its corners: the coplanar pieces
    // of a node then have the very same depth at a pixel where they meet, the later one drawn
    // wins it (LEQUAL) as in the painter's order, and the draw order's two views agree pixel for
    // pixel. Without it (the normal view) the depth is the rasterizer's, which lets the depth
    // test run before the shader.
    const polygonFragmentShader = (planeDepth) => `#version 300 es
precision highp float;
precision highp int;
uniform highp sampler2D uColours;
uniform highp sampler2D uState;
uniform highp sampler2D uPlanes;
uniform mat4 uView;
uniform vec2 uViewport;
uniform vec2 uProjectionScale;
uniform int uIdMode;
uniform int uSelected;
uniform float uNear;
uniform float uFar;
flat in uint vPolygon;
out vec4 outColour;
void main() {
  ivec2 at = ivec2(int(vPolygon & 4095u), int(vPolygon >> 12));
  vec4 plane = texelFetch(uPlanes, at, 0);
${planeDepth ? `  vec3 normal = mat3(uView) * plane.xyz;
  float distance = plane.w + dot(normal, uView[3].xyz);
  vec2 ndc = gl_FragCoord.xy / uViewport * 2.0 - 1.0;
  float depth = distance / dot(normal, vec3(ndc / uProjectionScale, -1.0));
  gl_FragDepth = clamp((depth - uNear) / (uFar - uNear), 0.0, 1.0);
` : ''}  if (uIdMode == 1) {
    uint id = vPolygon + 1u;
    outColour = vec4(float(id & 255u), float((id >> 8) & 255u), float((id >> 16) & 255u), 255.0) / 255.0;
    return;
  }
  vec4 stored = texelFetch(uColours, at, 0);
  vec3 colour = stored.rgb;
  colour *= 0.5 + 0.5 * abs(dot(plane.xyz, vec3(0.3665, 0.5759, 0.7330)));
  if (texelFetch(uState, at, 0).r < 0.6) colour = mix(colour, vec3(0.08, 0.09, 0.11), 0.75);
  if (!gl_FrontFacing && stored.a > 0.75) colour = mix(colour, vec3(0.35, 0.0, 0.0), 0.7);
  if (int(vPolygon) == uSelected) colour = mix(colour, vec3(1.0, 0.85, 0.1), 0.6);
  outColour = vec4(colour, 1.0);
}`;
    const sceneProgram = compile(polygonVertexShader, polygonFragmentShader(false));
    const planeDepthProgram = compile(polygonVertexShader, polygonFragmentShader(true));
    const overlayProgram = compile(`#version 300 es
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec4 aColour;
uniform mat4 uViewProjection;
out vec4 vColour;
void main() {
  gl_Position = uViewProjection * vec4(aPosition, 1.0);
  vColour = aColour;
}`, `#version 300 es
precision highp float;
uniform float uAlpha;
in vec4 vColour;
out vec4 outColour;
void main() {
  outColour = vec4(vColour.rgb, vColour.a * uAlpha);
}`);

    // Per polygon: its triangles (a fan), in polygon order, so each model's drawn and hidden
    // polygons are one range each. A polygon drawn from both sides gets its fan twice, the second
    // wound the other way, so back-face culling keeps its back (seen from inside the water).
    const vertexCount = vertices.length / 3;
    const vertexPolygon = new Uint32Array(vertexCount);
    const polygonIndexStart = new Uint32Array(polygonCount + 1);
    {
      let triangles = 0;
      for (let p = 0; p < polygonCount; ++p) {
        polygonIndexStart[p] = triangles * 3;
        const bothSides = (sourceFlags[polygons[p * 6 + 2]] & kSourceBothSides) !== 0;
        triangles += Math.max(0, polygons[p * 6 + 1] - 2) * (bothSides ? 2 : 1);
      }
      polygonIndexStart[polygonCount] = triangles * 3;
    }
    const indices = new Uint32Array(polygonIndexStart[polygonCount]);
    for (let p = 0; p < polygonCount; ++p) {
      const first = polygons[p * 6], count = polygons[p * 6 + 1];
      let at = polygonIndexStart[p];
      for (let v = 0; v < count; ++v) vertexPolygon[first + v] = p;
      for (let v = 1; v + 1 < count; ++v) {
        indices[at++] = first;
        indices[at++] = first + v;
        indices[at++] = first + v + 1;
      }
      if ((sourceFlags[polygons[p * 6 + 2]] & kSourceBothSides) === 0) continue;
      for (let v = 1; v + 1 < count; ++v) {
        indices[at++] = first;
        indices[at++] = first + v + 1;
        indices[at++] = first + v;
      }
    }
    timings.triangles = performance.now();

    const buffer = (target, data, usage = gl.STATIC_DRAW) => {
      const b = gl.createBuffer();
      gl.bindBuffer(target, b);
      gl.bufferData(target, data, usage);
      return b;
    };
    const positionBuffer = buffer(gl.ARRAY_BUFFER, vertices);
    const polygonBuffer = buffer(gl.ARRAY_BUFFER, vertexPolygon);
    // Vertex arrays on the same vertices, each with its index buffer: polygon order (the hidden
    // fragments, the submodels), the world front to back (the normal view: the nearest first,
    // so the depth test skips most of what lies behind) and back to front (the draw order's
    // views), the last two rewritten for each eye.
    const polygonVao = (elements) => {
      const vao = gl.createVertexArray();
      gl.bindVertexArray(vao);
      gl.bindBuffer(gl.ARRAY_BUFFER, positionBuffer);
      gl.enableVertexAttribArray(0);
      gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
      gl.bindBuffer(gl.ARRAY_BUFFER, polygonBuffer);
      gl.enableVertexAttribArray(1);
      gl.vertexAttribIPointer(1, 1, gl.UNSIGNED_INT, 0, 0);
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, elements);
      gl.bindVertexArray(null);
      return vao;
    };
    const polygonOrderVao = polygonVao(buffer(gl.ELEMENT_ARRAY_BUFFER, indices));
    const worldIndexCount = polygonIndexStart[worldDrawn];
    const nearFirstVao = polygonVao(buffer(gl.ELEMENT_ARRAY_BUFFER, worldIndexCount * 4, gl.DYNAMIC_DRAW));
    const farFirstVao = polygonVao(buffer(gl.ELEMENT_ARRAY_BUFFER, worldIndexCount * 4, gl.DYNAMIC_DRAW));

    // Per-polygon textures: colour (RGBA8), state (R8: shown, dimmed) and plane (RGBA32F).
    const textureRows = Math.max(1, Math.ceil(polygonCount / kTextureWidth));
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    const makeTexture = (internal, format, type, data) => {
      const texture = gl.createTexture();
      gl.bindTexture(gl.TEXTURE_2D, texture);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
      gl.texImage2D(gl.TEXTURE_2D, 0, internal, kTextureWidth, textureRows, 0, format, type, data);
      return texture;
    };
    const colourTexture = makeTexture(gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(kTextureWidth * textureRows * 4));
    const polygonState = new Uint8Array(kTextureWidth * textureRows).fill(kStateShown);
    const stateTexture = makeTexture(gl.R8, gl.RED, gl.UNSIGNED_BYTE, polygonState);
    // Each polygon's plane (normal, distance): the world's the plane of their node, the very same
    // for every fragment of the node; a submodel's its source polygon's through its first corner.
    const polygonPlanes = new Float32Array(kTextureWidth * textureRows * 4);
    for (let p = 0; p < polygonCount; ++p) {
      if (polygonModel(p) === 0 && polygons[p * 6 + 3] < nodeCount) {
        const plane = nodes[polygons[p * 6 + 3] * 6] * 4;
        for (let k = 0; k < 4; ++k) polygonPlanes[p * 4 + k] = planes[plane + k];
      } else {
        const source = polygons[p * 6 + 2], v = polygons[p * 6] * 3;
        const n = [sourceNormals[source * 3], sourceNormals[source * 3 + 1], sourceNormals[source * 3 + 2]];
        polygonPlanes.set(n, p * 4);
        polygonPlanes[p * 4 + 3] = n[0] * vertices[v] + n[1] * vertices[v + 1] + n[2] * vertices[v + 2];
      }
    }
    const planeTexture = makeTexture(gl.RGBA32F, gl.RGBA, gl.FLOAT, polygonPlanes);

    const uploadColours = (mode) => {
      const data = new Uint8Array(kTextureWidth * textureRows * 4);
      for (let p = 0; p < polygonCount; ++p) {
        const rgb = polygonColour(p, mode);
        data[p * 4] = Math.round(rgb[0] * 255);
        data[p * 4 + 1] = Math.round(rgb[1] * 255);
        data[p * 4 + 2] = Math.round(rgb[2] * 255);
        // Alpha 128 marks a polygon drawn from both sides: its back is not darkened as a back face.
        data[p * 4 + 3] = sourceFlags[polygons[p * 6 + 2]] & kSourceBothSides ? 128 : 255;
      }
      gl.bindTexture(gl.TEXTURE_2D, colourTexture);
      gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, kTextureWidth, textureRows, gl.RGBA, gl.UNSIGNED_BYTE, data);
    };
    const uploadState = () => {
      gl.bindTexture(gl.TEXTURE_2D, stateTexture);
      gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, kTextureWidth, textureRows, gl.RED, gl.UNSIGNED_BYTE, polygonState);
    };

    // A list of coloured vertices that grows as it is filled, and its vertex array.
    class Lines {
      constructor() {
        this.positions = new Float32Array(3 * 1024);
        this.colours = new Uint8Array(4 * 1024);
        this.count = 0;
        this.vao = gl.createVertexArray();
        this.positionBuffer = gl.createBuffer();
        this.colourBuffer = gl.createBuffer();
        gl.bindVertexArray(this.vao);
        gl.bindBuffer(gl.ARRAY_BUFFER, this.positionBuffer);
        gl.enableVertexAttribArray(0);
        gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
        gl.bindBuffer(gl.ARRAY_BUFFER, this.colourBuffer);
        gl.enableVertexAttribArray(1);
        gl.vertexAttribPointer(1, 4, gl.UNSIGNED_BYTE, true, 0, 0);
        gl.bindVertexArray(null);
      }
      add(x, y, z, rgba) {
        if (this.count * 3 === this.positions.length) {
          const positions = new Float32Array(this.positions.length * 2), colours = new Uint8Array(this.colours.length * 2);
          positions.set(this.positions);
          colours.set(this.colours);
          this.positions = positions;
          this.colours = colours;
        }
        const p = this.count * 3, c = this.count * 4;
        this.positions[p] = x;
        this.positions[p + 1] = y;
        this.positions[p + 2] = z;
        this.colours[c] = rgba[0];
        this.colours[c + 1] = rgba[1];
        this.colours[c + 2] = rgba[2];
        this.colours[c + 3] = rgba[3];
        ++this.count;
      }
      begin() {
        return {first: this.count, count: 0, lines: this};
      }
      close(range) {
        range.count = this.count - range.first;
        return range;
      }
      upload() {
        gl.bindBuffer(gl.ARRAY_BUFFER, this.positionBuffer);
        gl.bufferData(gl.ARRAY_BUFFER, this.positions.subarray(0, this.count * 3), gl.STATIC_DRAW);
        gl.bindBuffer(gl.ARRAY_BUFFER, this.colourBuffer);
        gl.bufferData(gl.ARRAY_BUFFER, this.colours.subarray(0, this.count * 4), gl.STATIC_DRAW);
      }
    }

    // Overlays: the volumes and the portals (built the first time one is shown), the leak, and
    // the edges of the camera's leaf (rebuilt when it changes).
    const overlay = (() => {
      const fixedLines = new Lines(), leafLines = new Lines(), leakLines = new Lines();
      const ranges = {};
      const addPortalPoint = (list, v, rgba) =>
        list.add(portalVertices[v * 3], portalVertices[v * 3 + 1], portalVertices[v * 3 + 2], rgba);
      const cellContents = (model, cell) => {
        if (model === 0) return cell < leafCount ? leafContents[cell] : -1;
        const first = modelLeafStart[model - 1], end = modelLeafStart[model];
        return cell < end - first ? modelLeafContents[first + cell] : -1;
      };
      const isVolume = (c) => c > 1 && c < contents.length;  // neither empty nor solid
      const openInside = (cell) => cell < leafCount && !(leafFlags[cell] & 1) && !contents[leafContents[cell]]?.opaque;
      const fan = (list, portal, rgba) => {
        const first = portalFirst[portal], count = portals[portal * 4];
        for (let v = 1; v + 1 < count; ++v) {
          addPortalPoint(list, first, rgba);
          addPortalPoint(list, first + v, rgba);
          addPortalPoint(list, first + v + 1, rgba);
        }
      };
      const edges = (list, portal, rgba) => {
        const first = portalFirst[portal], count = portals[portal * 4];
        for (let v = 0; v < count; ++v) {
          addPortalPoint(list, first + v, rgba);
          addPortalPoint(list, first + ((v + 1) % count), rgba);
        }
      };
      const counts = {volumes: {}, insidePortals: 0};
      let built = false;
      const build = () => {
        if (built) return;
        built = true;
        ranges.volumes = fixedLines.begin();
        for (let q = 0; q < portalCount; ++q) {
          const model = portals[q * 4 + 1];
          const a = cellContents(model, portals[q * 4 + 2]), b = cellContents(model, portals[q * 4 + 3]);
          if (a === b) continue;
          const c = isVolume(a) ? a : isVolume(b) ? b : -1;
          if (c < 0) continue;
          const rgb = contentsColours[c];
          fan(fixedLines, q, [rgb[0] * 255, rgb[1] * 255, rgb[2] * 255, 90]);
          counts.volumes[c] = (counts.volumes[c] || 0) + 1;
        }
        fixedLines.close(ranges.volumes);
        const inside = [];
        for (let q = 0; q < portalCount; ++q) {
          if (portals[q * 4 + 1] === 0 && openInside(portals[q * 4 + 2]) && openInside(portals[q * 4 + 3])) inside.push(q);
        }
        counts.insidePortals = inside.length;
        ranges.portal_faces = fixedLines.begin();
        for (const q of inside) fan(fixedLines, q, [90, 170, 255, 40]);
        fixedLines.close(ranges.portal_faces);
        ranges.portal_edges = fixedLines.begin();
        for (const q of inside) edges(fixedLines, q, [120, 190, 255, 200]);
        fixedLines.close(ranges.portal_edges);
        fixedLines.upload();
      };
      const leakPoints = meta.leak ? meta.leak.points : [];
      ranges.leak = leakLines.begin();
      for (let i = 0; i + 1 < leakPoints.length; ++i) {
        leakLines.add(leakPoints[i][0], leakPoints[i][1], leakPoints[i][2], kLeakColour);
        leakLines.add(leakPoints[i + 1][0], leakPoints[i + 1][1], leakPoints[i + 1][2], kLeakColour);
      }
      leakLines.close(ranges.leak);
      leakLines.upload();
      // The portals of each world leaf, for its cell's outline.
      const leafPortalStart = new Uint32Array(leafCount + 1);
      for (let q = 0; q < portalCount; ++q) {
        if (portals[q * 4 + 1] !== 0) continue;
        if (portals[q * 4 + 2] < leafCount) ++leafPortalStart[portals[q * 4 + 2] + 1];
        if (portals[q * 4 + 3] < leafCount) ++leafPortalStart[portals[q * 4 + 3] + 1];
      }
      for (let l = 0; l < leafCount; ++l) leafPortalStart[l + 1] += leafPortalStart[l];
      const leafPortalList = new Uint32Array(leafPortalStart[leafCount]);
      {
        const fillAt = leafPortalStart.slice(0, leafCount);
        for (let q = 0; q < portalCount; ++q) {
          if (portals[q * 4 + 1] !== 0) continue;
          if (portals[q * 4 + 2] < leafCount) leafPortalList[fillAt[portals[q * 4 + 2]]++] = q;
          if (portals[q * 4 + 3] < leafCount) leafPortalList[fillAt[portals[q * 4 + 3]]++] = q;
        }
      }
      const setLeaf = (leaf) => {
        leafLines.count = 0;
        ranges.leaf_edges = leafLines.begin();
        if (leaf >= 0 && leaf < leafCount) {
          for (let k = leafPortalStart[leaf]; k < leafPortalStart[leaf + 1]; ++k) {
            edges(leafLines, leafPortalList[k], [255, 220, 60, 255]);
          }
        }
        leafLines.close(ranges.leaf_edges);
        leafLines.upload();
      };
      return {ranges, setLeaf, build, counts, leakPoints};
    })();
    timings.overlays = performance.now();

    // Offscreen targets of a given size: the draw order's two views and the id images.
    const targets = new Map();
    const target = (name, width, height) => {
      let t = targets.get(name);
      if (t && t.width === width && t.height === height) return t;
      if (t) {
        gl.deleteFramebuffer(t.framebuffer);
        gl.deleteRenderbuffer(t.colour);
        gl.deleteRenderbuffer(t.depth);
      }
      t = {width, height, framebuffer: gl.createFramebuffer(), colour: gl.createRenderbuffer(), depth: gl.createRenderbuffer()};
      gl.bindRenderbuffer(gl.RENDERBUFFER, t.colour);
      gl.renderbufferStorage(gl.RENDERBUFFER, gl.RGBA8, width, height);
      gl.bindRenderbuffer(gl.RENDERBUFFER, t.depth);
      gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT32F, width, height);
      gl.bindFramebuffer(gl.FRAMEBUFFER, t.framebuffer);
      gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.RENDERBUFFER, t.colour);
      gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, t.depth);
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      targets.set(name, t);
      return t;
    };

    // ---- the camera -----------------------------------------------------------------------------

    const camera = {position: [0, 0, 0], yaw: 0, pitch: 0};
    const radians = Math.PI / 180;
    const forward = () => {
      const y = camera.yaw * radians, p = camera.pitch * radians;
      return [Math.cos(p) * Math.cos(y), Math.cos(p) * Math.sin(y), Math.sin(p)];
    };
    // Column-major matrices, as WebGL takes them. The map's frame is z up.
    const viewMatrix = () => {
      const f = forward();
      const rl = Math.hypot(f[0], f[1]) || 1;
      const r = [f[1] / rl, -f[0] / rl, 0];
      const u = [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]];
      const e = camera.position;
      const dot = (a) => a[0] * e[0] + a[1] * e[1] + a[2] * e[2];
      return [r[0], u[0], -f[0], 0, r[1], u[1], -f[1], 0, r[2], u[2], -f[2], 0, -dot(r), -dot(u), dot(f), 1];
    };
    const projectionMatrix = (aspect) => {
      const t = 1 / Math.tan((kFieldOfView * radians) / 2);
      const a = (far + near) / (near - far), b = (2 * far * near) / (near - far);
      return [t / aspect, 0, 0, 0, 0, t, 0, 0, 0, 0, a, -1, 0, 0, b, 0];
    };
    const multiply = (a, b) => {
      const out = new Array(16).fill(0);
      for (let c = 0; c < 4; ++c) {
        for (let r = 0; r < 4; ++r) {
          for (let k = 0; k < 4; ++k) out[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
        }
      }
      return out;
    };

    // ---- state ----------------------------------------------------------------------------------

    const options = {colour: 'material', hidden: false, submodels: true, volumes: false, portals: false, leaf: true,
                     leak: true, backFaces: !sealed, pvs: 'off', pvsLock: false};
    const order = {on: false, step: 0, playing: false};
    let cameraLeaf = -1;
    let pvsLeaf = -1;      // the leaf whose PVS is shown: the camera's, or where it was locked
    let pvsLeaves = null;  // its visible leaves, or null
    let pvsShown = worldDrawn;
    let stateVersion = 0;  // counts the changes of which polygons the PVS culls
    let selected = -1;

    const updatePvs = () => {
      const leaf = leafAt(camera.position);
      const from = options.pvsLock && pvsLeaf >= 0 ? pvsLeaf : leaf;
      if (leaf === cameraLeaf && from === pvsLeaf && !updatePvs.dirty) return;
      updatePvs.dirty = false;
      if (from !== pvsLeaf) overlay.setLeaf(from);
      cameraLeaf = leaf;
      pvsLeaf = from;
      pvsLeaves = visibleLeaves(from);
      polygonState.fill(kStateShown);
      pvsShown = worldDrawn;
      if (pvsLeaves) {
        const sees = new Uint8Array(leafCount);
        for (const l of pvsLeaves) sees[l] = 1;
        const culled = options.pvs === 'dim' ? kStateDimmed : options.pvs === 'hide' ? kStateCulled : kStateShown;
        pvsShown = 0;
        for (let f = 0; f < worldDrawn; ++f) {
          let visible = false;
          for (let k = facedStart[f]; k < facedStart[f + 1] && !visible; ++k) visible = sees[facedLeaves[k]] === 1;
          if (visible) ++pvsShown;
          else polygonState[f] = culled;
        }
      }
      ++stateVersion;
      uploadState();
    };
    updatePvs.dirty = true;

    // The world's order from the current eye, and the two index buffers made from it (the
    // polygons the PVS culls left out): the far-first one with the index count of each step.
    const sorted = {eye: null, version: -1, list: [], prefix: new Uint32Array(1)};
    const updateOrder = () => {
      const eye = camera.position;
      const sameEye = sorted.eye && sorted.eye[0] === eye[0] && sorted.eye[1] === eye[1] && sorted.eye[2] === eye[2];
      if (sameEye && sorted.version === stateVersion) return;
      if (!sameEye) {
        sorted.eye = eye.slice();
        sorted.list = drawOrder(eye);
      }
      sorted.version = stateVersion;
      const list = sorted.list;
      const farFirst = new Uint32Array(worldIndexCount), nearFirst = new Uint32Array(worldIndexCount);
      sorted.prefix = new Uint32Array(list.length + 1);
      let at = 0;
      for (let k = 0; k < list.length; ++k) {
        const f = list[k];
        if (polygonState[f] !== kStateCulled) {
          const from = polygonIndexStart[f], to = polygonIndexStart[f + 1];
          farFirst.set(indices.subarray(from, to), at);
          at += to - from;
        }
        sorted.prefix[k + 1] = at;
      }
      for (let k = list.length - 1, n = 0; k >= 0; --k) {
        const f = list[k];
        if (polygonState[f] === kStateCulled) continue;
        const from = polygonIndexStart[f], to = polygonIndexStart[f + 1];
        nearFirst.set(indices.subarray(from, to), n);
        n += to - from;
      }
      sorted.count = at;
      gl.bindVertexArray(farFirstVao);
      gl.bufferSubData(gl.ELEMENT_ARRAY_BUFFER, 0, farFirst.subarray(0, at));
      gl.bindVertexArray(nearFirstVao);
      gl.bufferSubData(gl.ELEMENT_ARRAY_BUFFER, 0, nearFirst.subarray(0, at));
      gl.bindVertexArray(null);
      order.step = Math.min(order.step, list.length);
    };

    // ---- drawing --------------------------------------------------------------------------------

    const setUniforms = (program, width, height, idMode) => {
      gl.useProgram(program.program);
      const view = viewMatrix(), projection = projectionMatrix(width / height);
      gl.uniformMatrix4fv(program.uniforms.uViewProjection, false, multiply(projection, view));
      if (program === overlayProgram) return;
      gl.uniformMatrix4fv(program.uniforms.uView, false, view);
      gl.uniform1f(program.uniforms.uNear, near);
      gl.uniform1f(program.uniforms.uFar, far);
      gl.uniform2f(program.uniforms.uViewport, width, height);
      gl.uniform2f(program.uniforms.uProjectionScale, projection[0], projection[5]);
      gl.uniform1i(program.uniforms.uIdMode, idMode ? 1 : 0);
      gl.uniform1i(program.uniforms.uSelected, idMode ? -1 : selected);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D, colourTexture);
      gl.uniform1i(program.uniforms.uColours, 0);
      gl.activeTexture(gl.TEXTURE1);
      gl.bindTexture(gl.TEXTURE_2D, stateTexture);
      gl.uniform1i(program.uniforms.uState, 1);
      gl.activeTexture(gl.TEXTURE2);
      gl.bindTexture(gl.TEXTURE_2D, planeTexture);
      gl.uniform1i(program.uniforms.uPlanes, 2);
    };
    const begin = (framebuffer, width, height, idMode) => {
      gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
      gl.viewport(0, 0, width, height);
      if (idMode) gl.clearColor(0, 0, 0, 0);
      else gl.clearColor(kBackground[0], kBackground[1], kBackground[2], 1);
      gl.clearDepth(1);
      gl.depthMask(true);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      if (options.backFaces) gl.disable(gl.CULL_FACE);
      else gl.enable(gl.CULL_FACE);
      gl.cullFace(gl.BACK);
      gl.frontFace(gl.CCW);
      gl.disable(gl.BLEND);
      gl.disable(gl.POLYGON_OFFSET_FILL);
    };
    const drawRange = (from, to) => {
      if (to > from) gl.drawElements(gl.TRIANGLES, to - from, gl.UNSIGNED_INT, from * 4);
    };

    // The level as the camera sees it, with the depth buffer.
    const drawScene = (framebuffer, width, height, idMode) => {
      updateOrder();
      begin(framebuffer, width, height, idMode);
      gl.enable(gl.DEPTH_TEST);
      gl.depthFunc(gl.LESS);
      setUniforms(sceneProgram, width, height, idMode);
      gl.bindVertexArray(nearFirstVao);
      drawRange(0, sorted.count);
      gl.bindVertexArray(polygonOrderVao);
      for (const m of models) {
        if (m.index !== 0 && options.submodels) {
          drawRange(polygonIndexStart[m.first_polygon], polygonIndexStart[m.first_polygon + m.drawn]);
        }
      }
      if (options.hidden) {
        // A little behind the drawn faces they share a plane with.
        gl.enable(gl.POLYGON_OFFSET_FILL);
        gl.polygonOffset(1, 2);
        for (const m of models) {
          if (m.index !== 0 && !options.submodels) continue;
          const first = m.first_polygon + m.drawn;
          drawRange(polygonIndexStart[first], polygonIndexStart[first + m.hidden]);
        }
        gl.disable(gl.POLYGON_OFFSET_FILL);
      }
      gl.bindVertexArray(null);
      if (!idMode) drawOverlays(width, height);
    };

    const drawOverlays = (width, height) => {
      setUniforms(overlayProgram, width, height, false);
      const r = overlay.ranges;
      const draw = (mode, range, alpha) => {
        if (!range || !range.count) return;
        gl.bindVertexArray(range.lines.vao);
        gl.uniform1f(overlayProgram.uniforms.uAlpha, alpha);
        gl.drawArrays(mode, range.first, range.count);
      };
      gl.disable(gl.CULL_FACE);
      gl.enable(gl.BLEND);
      gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
      gl.depthMask(false);
      if (options.volumes) draw(gl.TRIANGLES, r.volumes, 1);
      if (options.portals) {
        draw(gl.TRIANGLES, r.portal_faces, 1);
        draw(gl.LINES, r.portal_edges, 1);
      }
      gl.disable(gl.DEPTH_TEST);
      if (options.leaf) draw(gl.LINES, r.leaf_edges, 0.8);
      gl.disable(gl.BLEND);
      if (options.leak) draw(gl.LINES, r.leak, 1);
      gl.depthMask(true);
      gl.bindVertexArray(null);
    };

    // The draw order's two views: the first `step` polygons of the order painted in order without
    // a depth test, and the same polygons with the depth buffer (plane depths). Both agree pixel
    // for pixel at every step, the order being back to front.
    const drawOrderView = (framebuffer, width, height, painter, idMode) => {
      updateOrder();
      begin(framebuffer, width, height, idMode);
      if (painter) {
        gl.disable(gl.DEPTH_TEST);
        setUniforms(sceneProgram, width, height, idMode);
      } else {
        gl.enable(gl.DEPTH_TEST);
        gl.depthFunc(gl.LEQUAL);
        setUniforms(planeDepthProgram, width, height, idMode);
      }
      gl.bindVertexArray(farFirstVao);
      drawRange(0, sorted.prefix[order.step]);
      gl.bindVertexArray(null);
      if (painter && !idMode && order.step > 0 && order.step < sorted.list.length) {
        outlinePolygon(sorted.list[order.step - 1], width, height);
      }
    };
    // The newest polygon of the painter's view, outlined.
    const outline = new Lines();
    const outlinePolygon = (p, width, height) => {
      outline.count = 0;
      const first = polygons[p * 6], count = polygons[p * 6 + 1];
      for (let v = 0; v < count; ++v) {
        outline.add(vertices[(first + v) * 3], vertices[(first + v) * 3 + 1], vertices[(first + v) * 3 + 2], [255, 255, 255, 255]);
      }
      outline.upload();
      setUniforms(overlayProgram, width, height, false);
      gl.uniform1f(overlayProgram.uniforms.uAlpha, 1);
      gl.disable(gl.DEPTH_TEST);
      gl.bindVertexArray(outline.vao);
      gl.drawArrays(gl.LINE_LOOP, 0, count);
      gl.bindVertexArray(null);
    };

    const resize = () => {
      const ratio = window.devicePixelRatio || 1;
      const width = Math.max(2, Math.round(canvas.clientWidth * ratio));
      const height = Math.max(1, Math.round(canvas.clientHeight * ratio));
      if (canvas.width !== width || canvas.height !== height) {
        canvas.width = width;
        canvas.height = height;
      }
    };
    const halfWidth = () => Math.floor(canvas.width / 2);

    const render = () => {
      resize();
      updatePvs();
      const width = canvas.width, height = canvas.height;
      if (!order.on) {
        drawScene(null, width, height, false);
      } else {
        const half = halfWidth();
        const painter = target('painter', half, height), depth = target('depth', half, height);
        drawOrderView(painter.framebuffer, half, height, true, false);
        drawOrderView(depth.framebuffer, half, height, false, false);
        gl.bindFramebuffer(gl.FRAMEBUFFER, null);
        gl.clearColor(0, 0, 0, 1);
        gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
        gl.bindFramebuffer(gl.READ_FRAMEBUFFER, painter.framebuffer);
        gl.blitFramebuffer(0, 0, half, height, 0, 0, half, height, gl.COLOR_BUFFER_BIT, gl.NEAREST);
        gl.bindFramebuffer(gl.READ_FRAMEBUFFER, depth.framebuffer);
        gl.blitFramebuffer(0, 0, half, height, width - half, 0, width, height, gl.COLOR_BUFFER_BIT, gl.NEAREST);
        gl.bindFramebuffer(gl.READ_FRAMEBUFFER, null);
      }
      updateText();
    };

    // The polygon ids of a view (id + 1 per pixel, 0 where nothing is drawn), rendered now.
    // view: 'scene' (the normal view), 'painter' or 'depth' (the draw order's two views).
    const readIds = (view) => {
      resize();
      updatePvs();
      const scene = view === 'scene';
      const width = scene ? canvas.width : halfWidth(), height = canvas.height;
      const t = target('ids', width, height);
      if (scene) drawScene(t.framebuffer, width, height, true);
      else drawOrderView(t.framebuffer, width, height, view === 'painter', true);
      gl.bindFramebuffer(gl.FRAMEBUFFER, t.framebuffer);
      const pixels = new Uint8Array(width * height * 4);
      gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      return {width, height, pixels};
    };
    const idAt = (pixels, width, x, y) => {
      const i = (y * width + x) * 4;
      return pixels[i] + pixels[i + 1] * 256 + pixels[i + 2] * 65536 - 1;
    };

    // ---- what a face is -------------------------------------------------------------------------

    const describe = (p) => {
      if (!(p >= 0 && p < polygonCount)) return null;
      const model = models[polygonModel(p)];
      const source = polygons[p * 6 + 2];
      const brush = sourceBrush(source), material = sourceMaterial(source);
      const info = {
        polygon: p,
        model: model.index,
        hidden: polygonHidden(p),
        fragment: polygons[p * 6 + 4],
        source_polygon: source - model.first_source,
        brush: brush - model.first_brush,
        brush_name: meta.brush_names[brush],
        material: material < meta.materials.length ? meta.materials[material] : '',
        contents: contentsName(brushContents[brush]),
        node: polygons[p * 6 + 3],
        vertices: polygons[p * 6 + 1],
      };
      if (model.index !== 0 && model.entity !== undefined) info.entity = meta.entities[model.entity]?.classname;
      if (model.index === 0 && !info.hidden) {
        info.faced_leaves = Array.from(facedLeaves.subarray(facedStart[p], facedStart[p + 1]));
      }
      return info;
    };

    // ---- text -----------------------------------------------------------------------------------

    const element = (id) => document.getElementById(id);
    const fixed = (v) => (Math.abs(v) < 0.05 ? '0' : v.toFixed(1));
    const updateText = () => {
      const p = camera.position;
      const leafText = cameraLeaf >= 0 && cameraLeaf < leafCount ?
        `leaf ${cameraLeaf} ${contentsName(leafContents[cameraLeaf])}${leafFlags[cameraLeaf] & 1 ? ' (outside)' : ''}` :
        'no leaf';
      element('hud').textContent = `${fixed(p[0])} ${fixed(p[1])} ${fixed(p[2])}  yaw ${fixed(camera.yaw)} pitch ` +
        `${fixed(camera.pitch)}\n${leafText}`;
      let pvsText;
      if (!hasPvs) {
        pvsText = 'The file has no PVS (a sealed level compiled with --vis fast or full has one).';
      } else if (!pvsLeaves) {
        pvsText = `Leaf ${pvsLeaf} has no PVS row (solid, sky or outside): everything is drawn.`;
      } else {
        pvsText = `${options.pvsLock ? 'Kept at leaf' : 'Leaf'} ${pvsLeaf} (cluster ${pvsRowOfLeaf[pvsLeaf]}) sees ` +
          `${pvsLeaves.length} of the ${leavesWithRow} leaves with a row (${meta.pvs.mode} PVS); ${pvsShown} of ` +
          `${worldDrawn} world polygons face a leaf it sees` +
          (options.pvs === 'off' ? '.' : `, the other ${worldDrawn - pvsShown} ${options.pvs === 'dim' ? 'dimmed' : 'hidden'}.`);
      }
      element('pvs-status').textContent = pvsText;
      if (order.on) {
        const n = sorted.list.length, k = order.step;
        const step = element('order-step');
        step.max = n;
        step.value = k;
        let text = `${k} of ${n} polygons painted, from the eye at ${p.map(fixed).join(' ')}.`;
        if (k > 0) {
          const f = sorted.list[k - 1];
          text += ` The last: fragment ${f} (node ${polygons[f * 6 + 3]}, brush ` +
            `${meta.brush_names[sourceBrush(polygons[f * 6 + 2])]}).`;
        }
        element('order-status').textContent = text;
        element('order-play').textContent = order.playing ? 'pause' : 'play';
      }
    };
    const showSelection = (info) => {
      const box = element('selection');
      box.textContent = '';
      box.hidden = false;
      if (!info) {
        const p = document.createElement('p');
        p.textContent = 'Nothing there.';
        box.appendChild(p);
        return;
      }
      const rows = [
        ['polygon', info.hidden ? `hidden fragment ${info.fragment}` : `fragment ${info.fragment}`],
        ['model', info.model === 0 ? '0 (the world)' : `${info.model}${info.entity ? ' (' + info.entity + ')' : ''}`],
        ['source polygon', info.source_polygon],
        ['brush', `${info.brush} ${info.brush_name}`],
        ['material', info.material || '(none)'],
        ['contents', info.contents],
        ['tree node', info.node],
        ['vertices', info.vertices],
      ];
      if (info.faced_leaves) {
        const list = info.faced_leaves;
        rows.push(['faces leaves', list.slice(0, 12).join(' ') + (list.length > 12 ? ` ... (${list.length})` : '')]);
      }
      const tableElement = document.createElement('table');
      for (const [name, value] of rows) {
        const row = tableElement.insertRow();
        row.insertCell().textContent = name;
        row.insertCell().textContent = String(value);
      }
      box.appendChild(tableElement);
    };

    // ---- where the camera starts ------------------------------------------------------------------

    const start = {position: [0, 0, 0], yaw: 0, pitch: 0, what: ''};
    const centre = [0, 1, 2].map((k) => (bounds[0][k] + bounds[1][k]) / 2);
    // Whether one can stand at p: its leaf is neither opaque nor outside.
    const openAt = (p) => {
      if (!nodeCount) return false;
      const leaf = leafAt(p);
      return !(leafFlags[leaf] & 1) && !contents[leafContents[leaf]]?.opaque;
    };
    {
      const leak = overlay.leakPoints;
      const player = meta.entities.find((e) => e.classname === 'info_player_start');
      if (leak.length) {
        // Just above the path's start (16 units, less in a small level), looking along it, level
        // enough to keep the walls around in view when the path climbs or falls.
        const a = leak[0], lift = Math.min(16, diagonal / 64);
        const b = leak.find((q) => Math.hypot(q[0] - a[0], q[1] - a[1], q[2] - a[2]) >= 3 * lift) || leak[leak.length - 1];
        start.position = [a[0], a[1], a[2] + lift];
        const d = [b[0] - a[0], b[1] - a[1], b[2] - a[2] - lift];
        start.yaw = Math.atan2(d[1], d[0]) / radians;
        start.pitch = Math.max(-30, Math.min(30, Math.atan2(d[2], Math.hypot(d[0], d[1])) / radians));
        start.what = 'the start of the leak path';
      } else if (player) {
        start.position = [player.origin[0], player.origin[1], player.origin[2] + eyeHeight];
        start.yaw = player.yaw;
        start.what = 'info_player_start';
      } else if (openAt(centre)) {
        // The middle of the level, looking along its longer side.
        start.position = centre;
        start.yaw = bounds[1][0] - bounds[0][0] >= bounds[1][1] - bounds[0][1] ? 0 : 90;
        start.what = 'the middle of the level';
      } else {
        // Above the level, looking down at it.
        start.position = [centre[0] - diagonal * 0.45, centre[1] - diagonal * 0.45, centre[2] + diagonal * 0.4];
        start.yaw = 45;
        start.pitch = -32;
        start.what = 'a view of the whole level';
      }
    }
    const setCamera = (position, yaw, pitch) => {
      camera.position = position.slice(0, 3).map(Number);
      camera.yaw = Number(yaw) || 0;
      camera.pitch = Math.max(-89.9, Math.min(89.9, Number(pitch) || 0));
    };
    setCamera(start.position, start.yaw, start.pitch);

    // ---- moving ---------------------------------------------------------------------------------

    const speedSlider = element('speed');
    // From a 500th of the level's diagonal a second to its length in a second and a half.
    const speed = () => (diagonal / 500) * Math.pow(333, speedSlider.value / 100);
    const held = new Set();
    const moveKeys = {
      KeyW: [1, 0, 0], ArrowUp: [1, 0, 0], KeyS: [-1, 0, 0], ArrowDown: [-1, 0, 0],
      KeyA: [0, 1, 0], ArrowLeft: [0, 1, 0], KeyD: [0, -1, 0], ArrowRight: [0, -1, 0],
      KeyE: [0, 0, 1], PageUp: [0, 0, 1], KeyQ: [0, 0, -1], PageDown: [0, 0, -1],
    };
    const moving = () => [...held].some((k) => k in moveKeys);
    const move = (seconds) => {
      const f = forward();
      const ll = Math.hypot(f[0], f[1]) || 1;
      const left = [-f[1] / ll, f[0] / ll, 0];
      const d = [0, 0, 0];
      for (const k of held) {
        const m = moveKeys[k];
        if (!m) continue;
        for (let i = 0; i < 3; ++i) d[i] += m[0] * f[i] + m[1] * left[i] + (i === 2 ? m[2] : 0);
      }
      const length = Math.hypot(d[0], d[1], d[2]);
      if (!length) return;
      const distance = speed() * seconds * (held.has('ShiftLeft') || held.has('ShiftRight') ? 4 : 1);
      camera.position = camera.position.map((v, i) => v + (d[i] / length) * distance);
    };

    // Frames only on demand: one requestAnimationFrame per change, a chain of them only while a
    // movement key is held or the draw order plays.
    let frameRequested = false, lastTime = 0;
    const requestFrame = () => {
      if (frameRequested) return;
      frameRequested = true;
      requestAnimationFrame(frame);
    };
    const frame = (time) => {
      frameRequested = false;
      const seconds = lastTime ? Math.min(0.1, (time - lastTime) / 1000) : 0;
      if (moving()) move(seconds);
      if (order.playing) {
        const n = sorted.list.length;
        order.step = Math.min(n, order.step + Math.max(1, Math.round(n / 600)));
        if (order.step >= n) order.playing = false;
      }
      render();
      if (moving() || order.playing) {
        lastTime = time;
        requestFrame();
      } else {
        lastTime = 0;
      }
    };

    // ---- the controls ---------------------------------------------------------------------------

    const checkboxes = {hidden: 'show-hidden', submodels: 'show-submodels', volumes: 'show-volumes',
                        portals: 'show-portals', leaf: 'show-leaf', leak: 'show-leak', backFaces: 'show-backfaces',
                        pvsLock: 'pvs-lock'};
    const setOption = (name, value) => {
      if (!(name in options)) throw new Error('no option ' + name);
      options[name] = value;
      if (name === 'colour') uploadColours(value);
      if ((name === 'volumes' || name === 'portals') && value) overlay.build();
      if (name === 'pvs' || name === 'pvsLock') updatePvs.dirty = true;
      if (name === 'pvsLock' && value) pvsLeaf = leafAt(camera.position);
      if (checkboxes[name]) element(checkboxes[name]).checked = !!value;
      if (name === 'colour') element('colour').value = value;
      if (name === 'pvs') element('pvs').value = value;
      updateLegend();
      requestFrame();
    };
    const updateLegend = () => {
      const legend = element('legend');
      legend.textContent = '';
      const swatch = (rgb, label) => {
        const s = document.createElement('span');
        s.className = 'swatch';
        s.style.background = `rgb(${rgb.map((v) => Math.round(v * 255)).join(',')})`;
        legend.append(s, label);
      };
      if (options.colour === 'contents') {
        const present = new Set();
        for (let p = 0; p < polygonCount; ++p) present.add(polygonContents(p));
        for (const c of [...present].sort((a, b) => a - b)) swatch(contentsColours[c] || noMaterial, contentsName(c));
      } else if (options.colour === 'material') {
        legend.append(`${meta.materials.length} materials, one colour each (click a face for its name).`);
      } else {
        legend.append('One colour per brush.');
      }
      if (options.hidden) {
        legend.append(document.createElement('br'));
        swatch(kHiddenOutside, 'hidden, faced the void');
        swatch(kHiddenOpaque, 'hidden, faced only solids');
      }
      if (options.volumes) {
        legend.append(document.createElement('br'));
        const kinds = Object.keys(overlay.counts.volumes).map(Number).sort((a, b) => a - b);
        if (!kinds.length) legend.append('No leaf of other contents than empty and solid.');
        for (const c of kinds) swatch(contentsColours[c], contentsName(c));
      }
      if (options.portals) {
        legend.append(document.createElement('br'));
        legend.append(`${overlay.counts.insidePortals} portals between the leaves one can stand in.`);
      }
    };

    for (const [name, id] of Object.entries(checkboxes)) {
      element(id).checked = !!options[name];
      element(id).addEventListener('change', (e) => setOption(name, e.target.checked));
    }
    element('show-leak').disabled = !overlay.leakPoints.length;
    element('pvs-lock').disabled = !hasPvs;
    element('colour').addEventListener('change', (e) => setOption('colour', e.target.value));
    element('pvs').addEventListener('change', (e) => setOption('pvs', e.target.value));
    element('pvs').disabled = !hasPvs;
    const showSpeed = () => (element('speed-value').textContent = `${speed().toPrecision(3)} units/s`);
    speedSlider.addEventListener('input', showSpeed);
    showSpeed();

    // Jump to an entity: a point entity's origin at eye height, a brush entity's model seen from
    // a little way off.
    const jump = element('jump');
    meta.entities.forEach((e, i) => {
      if (e.classname === 'worldspawn') return;
      const option = document.createElement('option');
      option.value = String(i);
      option.textContent = `${e.classname}${e.name ? ' ' + e.name : ''} (${e.origin.map(Math.round).join(' ')})`;
      jump.appendChild(option);
    });
    const jumpTo = (i) => {
      const e = meta.entities[i];
      if (!e) return;
      const model = e.model !== undefined ? models.find((m) => m.index === e.model) : null;
      if (model && model.bounds) {
        const b = model.bounds;
        const c = [0, 1, 2].map((k) => (b[0][k] + b[1][k]) / 2);
        const size = Math.hypot(b[1][0] - b[0][0], b[1][1] - b[0][1], b[1][2] - b[0][2]);
        const y = e.yaw * radians, off = size + 4 * eyeHeight;
        setCamera([c[0] - Math.cos(y) * off, c[1] - Math.sin(y) * off, c[2] + eyeHeight], e.yaw, 0);
      } else {
        setCamera([e.origin[0], e.origin[1], e.origin[2] + eyeHeight], e.yaw, 0);
      }
      requestFrame();
    };
    jump.addEventListener('change', () => {
      jumpTo(Number(jump.value));
      jump.blur();
    });
    element('home').addEventListener('click', () => {
      setCamera(start.position, start.yaw, start.pitch);
      requestFrame();
    });

    const setOrder = (on) => {
      order.on = on;
      order.playing = false;
      element('order-controls').hidden = !on;
      element('order-labels').hidden = !on;
      element('order-toggle').textContent = on ? 'Back to the view' : 'Draw order from here';
      if (on) {
        updateOrder();
        order.step = sorted.list.length;
      }
      requestFrame();
    };
    const stepTo = (k) => {
      order.step = Math.max(0, Math.min(sorted.list.length, k));
      requestFrame();
    };
    element('order-toggle').addEventListener('click', () => setOrder(!order.on));
    element('order-first').addEventListener('click', () => stepTo(0));
    element('order-back').addEventListener('click', () => stepTo(order.step - 1));
    element('order-forward').addEventListener('click', () => stepTo(order.step + 1));
    element('order-last').addEventListener('click', () => stepTo(sorted.list.length));
    element('order-step').addEventListener('input', (e) => stepTo(Number(e.target.value)));
    element('order-play').addEventListener('click', () => {
      if (order.step >= sorted.list.length) order.step = 0;
      order.playing = !order.playing;
      requestFrame();
    });

    const typing = (e) => (e.target instanceof HTMLInputElement && e.target.type !== 'checkbox' &&
                           e.target.type !== 'range') || e.target instanceof HTMLSelectElement;
    const toggles = {KeyH: 'hidden', KeyM: 'submodels', KeyV: 'volumes', KeyP: 'portals', KeyL: 'leaf', KeyK: 'leak',
                     KeyB: 'backFaces', KeyF: 'pvsLock'};
    window.addEventListener('keydown', (e) => {
      if (typing(e) || e.ctrlKey || e.metaKey || e.altKey) return;
      if (e.code in moveKeys || e.code.startsWith('Shift')) {
        held.add(e.code);
        e.preventDefault();
        requestFrame();
      } else if (e.code in toggles) {
        setOption(toggles[e.code], !options[toggles[e.code]]);
      } else if (e.code === 'Escape') {
        selected = -1;
        element('selection').hidden = true;
        requestFrame();
      } else if (e.code === 'KeyO') {
        setOrder(!order.on);
      } else if (e.code === 'BracketLeft' && order.on) {
        stepTo(order.step - 1);
      } else if (e.code === 'BracketRight' && order.on) {
        stepTo(order.step + 1);
      }
    });
    window.addEventListener('keyup', (e) => held.delete(e.code));
    window.addEventListener('blur', () => held.clear());
    window.addEventListener('resize', requestFrame);

    // The face under canvas pixel (x, y), counted from the top left; in the draw order's views,
    // in the half clicked.
    const pickAt = (x, y) => {
      let view = 'scene';
      if (order.on) {
        view = x < halfWidth() ? 'painter' : 'depth';
        if (view === 'depth') x -= canvas.width - halfWidth();
      }
      const ids = readIds(view);
      if (x < 0 || x >= ids.width || y < 0 || y >= ids.height) return null;
      return describe(idAt(ids.pixels, ids.width, x, ids.height - 1 - y));
    };

    // Drag to look; a click that does not drag picks the face under it.
    let drag = null;
    canvas.addEventListener('pointerdown', (e) => {
      drag = {x: e.clientX, y: e.clientY, moved: false, yaw: camera.yaw, pitch: camera.pitch};
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener('pointermove', (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      if (!drag.moved && Math.hypot(dx, dy) < 4) return;
      drag.moved = true;
      setCamera(camera.position, drag.yaw - dx * 0.25, drag.pitch - dy * 0.25);
      requestFrame();
    });
    canvas.addEventListener('pointerup', (e) => {
      if (drag && !drag.moved) {
        const box = canvas.getBoundingClientRect();
        const ratio = canvas.width / box.width;
        const info = pickAt(Math.floor((e.clientX - box.left) * ratio), Math.floor((e.clientY - box.top) * ratio));
        selected = info ? info.polygon : -1;
        showSelection(info);
        requestFrame();
      }
      drag = null;
    });
    canvas.addEventListener('wheel', (e) => {
      e.preventDefault();
      speedSlider.value = Math.max(0, Math.min(100, Number(speedSlider.value) - Math.sign(e.deltaY) * 4));
      showSpeed();
    }, {passive: false});

    // ---- start ----------------------------------------------------------------------------------

    element('summary').textContent = `${worldDrawn} polygons drawn in the world (${world.hidden} hidden), ` +
      `${nodeCount} nodes, ${leafCount} leaves, ${models.length - 1} submodels, ${meta.entities.length} entities. ` +
      `The camera starts at ${start.what}.` +
      (meta.leak ? ` Leak path from ${meta.leak.source}: ${overlay.leakPoints.length} points.` : '');
    uploadColours(options.colour);
    updateLegend();
    timings.controls = performance.now();
    render();
    // The first frame, finished: what the page's load time is measured to.
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
    timings.frame = performance.now();

    const toBase64 = (array) => {
      let text = '';
      for (let i = 0; i < array.length; i += 0x8000) text += String.fromCharCode.apply(null, array.subarray(i, i + 0x8000));
      return btoa(text);
    };

    // For scripts and the tests (docs/viewer.md, "Scripting the page"): everything a user can do,
    // and what the page computed.
    window.gbspViewer = {
      loadMilliseconds: timings.frame,
      timings,
      meta,
      state: () => ({
        camera: {position: camera.position.slice(), yaw: camera.yaw, pitch: camera.pitch},
        start: start.what,
        leaf: cameraLeaf,
        pvs_leaf: pvsLeaf,
        cluster: hasPvs && pvsLeaf >= 0 && pvsRowOfLeaf[pvsLeaf] !== kNoRow ? pvsRowOfLeaf[pvsLeaf] : null,
        pvs_leaves: pvsLeaves ? pvsLeaves.length : null,
        pvs_shown: pvsShown,
        world_drawn: worldDrawn,
        polygons: polygonCount,
        options: {...options},
        order: {on: order.on, step: order.step, length: sorted.list.length},
        leak_points: overlay.leakPoints.length,
        canvas: [canvas.width, canvas.height],
      }),
      setCamera: (position, yaw, pitch) => {
        setCamera(position, yaw, pitch);
        render();
      },
      set: (name, value) => {
        setOption(name, value);
        render();
      },
      jumpTo: (entity) => {
        jumpTo(entity);
        render();
      },
      drawOrder: () => drawOrder(camera.position),
      setOrder: (on, step) => {
        setOrder(!!on);
        if (step !== undefined) order.step = Math.max(0, Math.min(sorted.list.length, step));
        render();
      },
      pvsLeaves: () => (pvsLeaves ? pvsLeaves.slice() : null),
      // Per world fragment, 255 (drawn), 96 (dimmed) or 0 (hidden) by the PVS option.
      polygonStates: () => Array.from(polygonState.subarray(0, worldDrawn)),
      readIds: (view) => {
        const ids = readIds(view || 'scene');
        return {width: ids.width, height: ids.height, base64: toBase64(ids.pixels)};
      },
      // The canvas as shown (RGBA, bottom row first).
      readCanvas: () => {
        const pixels = new Uint8Array(canvas.width * canvas.height * 4);
        gl.bindFramebuffer(gl.FRAMEBUFFER, null);
        gl.readPixels(0, 0, canvas.width, canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
        return {width: canvas.width, height: canvas.height, base64: toBase64(pixels)};
      },
      pick: (x, y) => pickAt(x, y),
      describe,
      render,
    };
    return window.gbspViewer;
  }
})();

// Runs the Khronos glTF validator on each file given; prints its summary and exits 1 when
// a file has errors or warnings.
// usage: node validate_gltf.js MODULE_DIR FILE...
const path = require('path');
const fs = require('fs');
const validator = require(path.join(path.resolve(process.argv[2]), 'node_modules', 'gltf-validator'));

async function main() {
  let bad = 0;
  for (const file of process.argv.slice(3)) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
      uri: path.basename(file),
      externalResourceFunction: () => Promise.reject(new Error('no external resources expected')),
    });
    const issues = report.issues;
    console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ${issues.numInfos} infos, ` +
                `${issues.numHints} hints (validator ${report.validatorVersion})`);
    for (const message of issues.messages) {
      if (message.severity <= 1) console.log(`  ${message.code} ${message.pointer || ''}: ${message.message}`);
    }
    if (issues.numErrors > 0 || issues.numWarnings > 0) bad++;
  }
  process.exit(bad ? 1 : 0);
}
main().catch((e) => { console.error(e); process.exit(1); });

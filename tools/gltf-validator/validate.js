#!/usr/bin/env node
// Validates one .glb/.gltf with the Khronos glTF validator; prints the
// issue counts as JSON and exits 1 when there is any error.
'use strict';
const fs = require('fs');
const validator = require('gltf-validator');
const path = process.argv[2];
if (!path) { console.error('usage: validate.js FILE.glb'); process.exit(2); }
const bytes = new Uint8Array(fs.readFileSync(path));
validator.validateBytes(bytes, { uri: path, maxIssues: 100 }).then((report) => {
  const i = report.issues;
  console.log(JSON.stringify({ file: path, errors: i.numErrors, warnings: i.numWarnings,
    messages: i.messages.filter((m) => m.severity === 0).slice(0, 10) }));
  process.exit(i.numErrors > 0 ? 1 : 0);
}).catch((e) => { console.error(path + ': validator failed: ' + e); process.exit(2); });

#!/usr/bin/env node
// Runs the Khronos glTF validator (npm package gltf-validator) on one .glb or .gltf file and
// prints one JSON line: {"file", "errors", "warnings", "infos", "hints", "messages"} (messages:
// the first 50 issues, code, severity 0 error .. 3 hint, pointer, text).
// Usage: node scripts/validate-gltf.js FILE [VALIDATOR_DIR]
// VALIDATOR_DIR is the prefix given to scripts/install-gltf-validator.sh (default: the
// RADBAKE_GLTF_VALIDATOR environment variable, else ~/.cache/radbake/gltf-validator).
// Exit code: 0 when the file has no errors, 1 when it has some, 2 when it cannot be validated.
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');

const file = process.argv[2];
if (!file) {
    console.error('usage: node validate-gltf.js FILE [VALIDATOR_DIR]');
    process.exit(2);
}
const dir = process.argv[3] || process.env.RADBAKE_GLTF_VALIDATOR ||
    path.join(os.homedir(), '.cache', 'radbake', 'gltf-validator');
let validator;
try {
    validator = require(require.resolve('gltf-validator', {paths: [dir]}));
} catch (e) {
    console.error(`validate-gltf: no gltf-validator under ${dir} ` +
                  '(run scripts/install-gltf-validator.sh)');
    process.exit(2);
}
let bytes;
try {
    bytes = new Uint8Array(fs.readFileSync(file));
} catch (e) {
    console.error(`${file}: cannot read (${e.message})`);
    process.exit(2);
}
const external = (uri) => new Promise((resolve, reject) => {
    try {
        resolve(new Uint8Array(
            fs.readFileSync(path.join(path.dirname(file), decodeURIComponent(uri)))));
    } catch (e) {
        reject(e.toString());
    }
});
validator.validateBytes(bytes, {uri: path.basename(file), externalResourceFunction: external,
                                maxIssues: 0})
    .then((report) => {
        const issues = report.issues;
        console.log(JSON.stringify({
            file: file,
            validator: report.validatorVersion,
            errors: issues.numErrors,
            warnings: issues.numWarnings,
            infos: issues.numInfos,
            hints: issues.numHints,
            messages: issues.messages.slice(0, 50),
        }));
        process.exit(issues.numErrors === 0 ? 0 : 1);
    })
    .catch((e) => {
        console.error(`${file}: the validator failed: ${e}`);
        process.exit(2);
    });

#!/usr/bin/env node
// Runs the Khronos glTF-Validator (npm "gltf-validator", offline) on each file given and prints
// one JSON validation report per line, in argument order. Exit 0 when every file was validated
// (whatever its issues: read the reports), 2 on bad usage or when the validator could not run.
"use strict";
const fs = require("fs");
const path = require("path");
const validator = require("gltf-validator");

async function main(files) {
  if (files.length === 0) {
    console.error("usage: node validate.js FILE.glb|FILE.gltf...");
    return 2;
  }
  for (const file of files) {
    const full = path.resolve(file);
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(full)), {
      uri: path.basename(full),
      maxIssues: 0, // unlimited
      writeTimestamp: false,
      externalResourceFunction: (uri) =>
        new Promise((resolve, reject) => {
          fs.readFile(path.resolve(path.dirname(full), decodeURIComponent(uri)), (err, data) =>
            err ? reject(err.toString()) : resolve(new Uint8Array(data)));
        }),
    });
    process.stdout.write(JSON.stringify(report) + "\n");
  }
  return 0;
}

main(process.argv.slice(2)).then(
  (code) => process.exit(code),
  (err) => {
    console.error(`gltf-validator failed: ${err}`);
    process.exit(2);
  },
);

// Validates GLB / glTF files with the Khronos glTF-Validator.
// Usage: node validate.mjs FILE...
// One line per file: error / warning counts and the first few error messages.
// Exits 1 when any file has errors (or cannot be read), 2 without arguments.

import { readFile } from "node:fs/promises";
import validator from "gltf-validator";

const SHOWN_ERRORS = 5;

// Everything meshwalk writes is self-contained, so an external reference is an error.
const refuseExternal = (uri) =>
  Promise.reject(new Error(`external resource ${uri} refused: GLBs must be self-contained`));

async function validate(path) {
  const bytes = new Uint8Array(await readFile(path));
  const report = await validator.validateBytes(bytes, {
    uri: path,
    externalResourceFunction: refuseExternal,
    maxIssues: 0,
  });
  const { numErrors, numWarnings, messages } = report.issues;
  const errors = messages
    .filter((m) => m.severity === 0)
    .slice(0, SHOWN_ERRORS)
    .map((m) => `${m.code} at ${m.pointer ?? "?"}: ${m.message}`);
  const detail = errors.length ? ` | ${errors.join(" | ")}` : "";
  console.log(`${path}: ${numErrors} errors, ${numWarnings} warnings${detail}`);
  return numErrors;
}

const paths = process.argv.slice(2);
if (paths.length === 0) {
  console.error("usage: node validate.mjs FILE...");
  process.exit(2);
}
let failed = false;
for (const path of paths) {
  try {
    failed = (await validate(path)) > 0 || failed;
  } catch (error) {
    console.log(`${path}: cannot be validated: ${error.message ?? error}`);
    failed = true;
  }
}
process.exit(failed ? 1 : 0);

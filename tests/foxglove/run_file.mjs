// ctest's command for one Foxglove test file: node's test runner on it, its spec report on stdout,
// and an exit status ctest can tell apart. node --test exits 0 when every test skipped, so ctest
// would say Passed for a file whose tests never ran (outside tools/netns.sh, say); here a file
// whose tests all skipped exits 77 (SKIP_RETURN_CODE in CMakeLists.txt) after a line saying why.
// One ctest test is one file, so it runs whole or skips whole: a file with some tests skipped and
// others run fails, naming the skipped ones.
// Usage: node tests/foxglove/run_file.mjs FILE.test.mjs
import process from "node:process";
import { run } from "node:test";
import { spec } from "node:test/reporters";

const kSkipExitCode = 77;
const file = process.argv[2];
if (!file) {
  console.error("usage: node run_file.mjs FILE.test.mjs");
  process.exit(2);
}

let passed = 0, failed = 0;
const skipped = []; // [name, reason]
const stream = run({ files: [file] });
// Top-level tests only (nesting 0): a subtest's result is its parent's.
stream.on("test:pass", (t) => {
  if (t.nesting !== 0) return;
  if (t.skip !== undefined) skipped.push([t.name, t.skip === true ? "no reason given" : String(t.skip)]);
  else passed += 1;
});
stream.on("test:fail", (t) => {
  if (t.nesting === 0) failed += 1;
});

const report = stream.compose(spec);
report.pipe(process.stdout);
report.on("end", () => {
  const reasons = [...new Set(skipped.map(([, why]) => why))].join("; ");
  if (failed > 0) {
    process.exitCode = 1;
  } else if (passed === 0 && skipped.length > 0) {
    console.log(`skipped: ${reasons}`);
    process.exitCode = kSkipExitCode;
  } else if (skipped.length > 0) {
    console.log(`${skipped.length} test(s) skipped beside ${passed} that ran (${skipped.map(([name]) => name).join(", ")}): ` +
      `a ctest test is one file and must run whole or skip whole (${reasons})`);
    process.exitCode = 1;
  } else if (passed === 0) {
    console.log(`no test ran in ${file}`);
    process.exitCode = 1;
  }
});

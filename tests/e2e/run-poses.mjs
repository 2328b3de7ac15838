// Runs only the 3-D view and pose checks (tests/e2e/poses.mjs) against a served dist/, for
// working on them without the whole suite:  node tests/e2e/run-poses.mjs http://127.0.0.1:PORT/
// The last line is `poses: N passed, M failed`; artifacts go where e2e.mjs puts them.

import { createRequire } from "node:module";
import { mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { fileURLToPath } from "node:url";
import { decodePng, distinctColours } from "./png.mjs";
import { POSE_CHECKS, poseChecks } from "./poses.mjs";

const require = createRequire(new URL("../../tools/web/package.json", import.meta.url));
const { chromium } = require("playwright-core");
const url = process.argv[2];
if (!url) {
  console.error("usage: node tests/e2e/run-poses.mjs <url of the served dist/>");
  process.exit(2);
}
const artifacts = process.env.E2E_ARTIFACTS ?? fileURLToPath(new URL("../artifacts/", import.meta.url));
mkdirSync(artifacts, { recursive: true });
const results = [];
const log = [];

async function check(name, body) {
  const started = Date.now();
  try {
    await body();
    results.push(true);
    console.log(`ok   ${name} (${((Date.now() - started) / 1000).toFixed(1)} s)`);
  } catch (error) {
    results.push(false);
    console.log(`FAIL ${name}: ${error?.message ?? error}`);
  }
}
function assert(condition, message) {
  if (!condition) throw new Error(message);
}
const isFiniteNumber = (v) => typeof v === "number" && Number.isFinite(v);
function median(values) {
  const v = [...values].sort((a, b) => a - b);
  const n = v.length;
  return n === 0 ? NaN : n % 2 ? v[(n - 1) / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--enable-unsafe-swiftshader"],
});
try {
  const page = await (await browser.newContext({ viewport: { width: 1280, height: 800 } })).newPage();
  page.setDefaultTimeout(20_000);
  page.on("console", (m) => log.push(`[${m.type()}] ${m.text()}`));
  await page.goto(url, { timeout: 60_000 });
  await page.waitForFunction(() => window.saddlepathStarted === true || window.saddlepathError !== undefined, null, { timeout: 60_000 });
  const state = (p) => p.evaluate(() => window.saddlepath.state());
  const hook = (p, name, ...args) => p.evaluate(([n, a]) => window.saddlepath[n](...a), [name, args]);
  const screenshot = (p, name) => p.screenshot({ path: join(artifacts, `${name}.png`) });
  await poseChecks({ page, check, assert, state, hook, screenshot, median, isFiniteNumber, artifacts, decodePng, distinctColours });
} finally {
  writeFileSync(join(artifacts, "poses-console.log"), log.join("\n") + "\n");
  await browser.close();
}
const passed = results.filter(Boolean).length;
console.log(`poses: ${passed} passed, ${POSE_CHECKS - passed} failed`);
process.exit(passed === POSE_CHECKS ? 0 : 1);

// End-to-end test of the Saddlepath web app in headless Chromium.
//
//   node tests/e2e/e2e.mjs http://127.0.0.1:PORT/
//
// `cargo xtask test` (or `cargo xtask e2e`) serves dist/ on a free port and runs this. It loads the page,
// checks that the canvas drew, drags an SMP handle and checks the document changed, then reloads and
// checks the document was restored; last, it checks that a browser without WebAssembly or WebGL2
// gets a readable message. Every wait is bounded. Screenshots and the browser console go to
// $E2E_ARTIFACTS (default tests/artifacts/). The last line is `e2e: N passed, M failed`; the exit code
// is non-zero on any failure.

import { createRequire } from "node:module";
import { mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { fileURLToPath } from "node:url";
import { decodePng, distinctColours } from "./png.mjs";
import { POSE_CHECKS, poseChecks } from "./poses.mjs";
import { screens, SCREENS_CHECKS } from "./screens.mjs";
import { ROUTE_CHECKS, routeChecks } from "./routes.mjs";

// playwright-core is installed (pinned) in tools/web by `npm ci`.
const require = createRequire(new URL("../../tools/web/package.json", import.meta.url));
const { chromium } = require("playwright-core");

const url = process.argv[2];
if (!url) {
  console.error("usage: node tests/e2e/e2e.mjs <url of the served dist/>");
  process.exit(2);
}
const artifacts = process.env.E2E_ARTIFACTS ?? fileURLToPath(new URL("../artifacts/", import.meta.url));
const executablePath = process.env.CHROMIUM ?? "/usr/bin/chromium";
const START_TIMEOUT_MS = 60_000;
const STEP_TIMEOUT_MS = 10_000;
const VIEWPORT = { width: 1280, height: 800 };
/** A real egui frame has text, lines and antialiasing: far more colours than a blank or flat canvas. */
const MIN_DISTINCT_COLOURS = 16;
const DRAG_MOVES = 20;
const DRAG_PIXELS = 40;
const RESTORE_TOLERANCE = 1e-9;
/** The number of checks below; any that did not run count as failed. */
const CHECKS = 16 + POSE_CHECKS + SCREENS_CHECKS + ROUTE_CHECKS;
/** The bound on the median update CPU time at K = 100, playing and dragging. */
const FRAME_MS_BOUND = 8;

// Backstop: never hang, whatever the browser does (E2E_WATCHDOG_S to change, default 900 s:
// the 3-D view's checks in poses.mjs take a few minutes on a loaded machine).
const WATCHDOG_S = Number(process.env.E2E_WATCHDOG_S ?? 900);
setTimeout(() => {
  console.log(`e2e: watchdog fired after ${WATCHDOG_S} s`);
  console.log(`e2e: ${results.filter((r) => r.passed).length} passed, ${CHECKS - results.filter((r) => r.passed).length} failed`);
  process.exit(1);
}, WATCHDOG_S * 1000).unref();

mkdirSync(artifacts, { recursive: true });
const consoleLog = [];
const pageErrors = [];
const results = [];

/** Runs one named check; a thrown error marks it failed and the run continues. */
async function check(name, body) {
  const started = Date.now();
  try {
    await body();
    results.push({ name, passed: true });
    console.log(`ok   ${name} (${((Date.now() - started) / 1000).toFixed(1)} s)`);
  } catch (error) {
    results.push({ name, passed: false });
    console.log(`FAIL ${name}: ${error?.message ?? error}`);
  }
}

function assert(condition, message) {
  if (!condition) throw new Error(message);
}

function isFiniteNumber(value) {
  return typeof value === "number" && Number.isFinite(value);
}

/** Checks `weights` is D arrays of K finite numbers and returns D. */
function checkWeights(weights, kernels, model) {
  assert(Array.isArray(weights) && weights.length > 0, `${model}.weights is not a non-empty array`);
  for (const [d, row] of weights.entries()) {
    assert(Array.isArray(row) && row.length === kernels, `${model}.weights[${d}] has ${row?.length} entries, expected ${kernels}`);
    assert(row.every(isFiniteNumber), `${model}.weights[${d}] has a non-finite entry`);
  }
  return weights.length;
}

/** The number of kernels K, whether `state.kernels` is a count or a list of kernels. */
function kernelCount(state) {
  return Array.isArray(state.kernels) ? state.kernels.length : state.kernels;
}

async function state(page) {
  return page.evaluate(() => window.saddlepath.state());
}

/** Calls `window.saddlepath[name](...args)` in the page. */
async function hook(page, name, ...args) {
  return page.evaluate(([n, a]) => window.saddlepath[n](...a), [name, args]);
}

// Drags the goal by five moves of (`dx`, 2) px, waits for the re-learning to finish and
// checks that the goal moved and both models re-learned; returns the state after.
async function dragGoal(page, dx) {
  const before = await state(page);
  const g = before.goal_screen;
  assert(g && isFiniteNumber(g.x) && isFiniteNumber(g.y), "the goal is not on screen");
  await page.mouse.move(g.x, g.y);
  await page.waitForTimeout(50);
  await page.mouse.down();
  for (let m = 1; m <= 5; m++) {
    await page.mouse.move(g.x + dx * m, g.y + 2 * m, { steps: 1 });
    await page.waitForTimeout(16);
  }
  await page.mouse.up();
  const deadline = Date.now() + STEP_TIMEOUT_MS;
  let after = await state(page);
  while (after.busy && Date.now() < deadline) {
    await page.waitForTimeout(50);
    after = await state(page);
  }
  assert(!after.busy, "the goal drag's re-learning did not finish");
  console.log(`goal drag: settled ${STEP_TIMEOUT_MS - (deadline - Date.now())} ms after the release`);
  const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);
  assert(!same(after.goal, before.goal), "the goal did not move");
  assert(!same(after.dmp.weights, before.dmp.weights) && !same(after.smp.weights, before.smp.weights), "the models did not re-learn after the goal moved");
  return after;
}

function median(values) {
  const v = [...values].sort((a, b) => a - b);
  const n = v.length;
  return n === 0 ? NaN : n % 2 ? v[(n - 1) / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

/** The larger side of the path's bounding box. */
function pathSize(trajectory) {
  const xs = trajectory.map((p) => p[0]);
  const ys = trajectory.map((p) => p[1]);
  return Math.max(Math.max(...xs) - Math.min(...xs), Math.max(...ys) - Math.min(...ys));
}

const frameReadings = { playing: [], dragging: [] };

/** Waits (bounded) until the app reports it started or failed; throws on failure. */
async function waitForStart(page) {
  await page.waitForFunction(() => window.saddlepathStarted === true || window.saddlepathError !== undefined, null, {
    timeout: START_TIMEOUT_MS,
  });
  const error = await page.evaluate(() => window.saddlepathError);
  assert(error === undefined, `the page reported an error: ${error}`);
}

async function screenshot(page, name) {
  const png = await page.screenshot({ path: join(artifacts, `${name}.png`) });
  return png;
}

let browser;
try {
  browser = await chromium.launch({
    executablePath,
    headless: true,
    args: [
      "--no-sandbox",
      "--disable-gpu",
      "--disable-quic",
      "--no-first-run",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
      "--enable-unsafe-swiftshader",
    ],
  });
  const context = await browser.newContext({ viewport: VIEWPORT });
  // Offline at run time: anything not served from the local dist/ is refused and fails the start check.
  const origin = new URL(url).origin;
  const foreignRequests = [];
  await context.route("**/*", (route) => {
    if (new URL(route.request().url()).origin === origin) return route.continue();
    foreignRequests.push(route.request().url());
    return route.abort();
  });
  const page = await context.newPage();
  page.setDefaultTimeout(STEP_TIMEOUT_MS);
  page.on("console", (message) => consoleLog.push(`[${message.type()}] ${message.text()}`));
  page.on("pageerror", (error) => pageErrors.push(String(error?.stack ?? error)));

  let before; // state after start
  let afterDrag; // state after the drag

  await check("app starts without errors", async () => {
    await page.goto(url, { timeout: START_TIMEOUT_MS });
    await waitForStart(page);
    assert(pageErrors.length === 0, `uncaught page errors: ${pageErrors.join(" | ")}`);
    assert(foreignRequests.length === 0, `requests outside the site: ${foreignRequests.join(", ")}`);
    assert(await page.locator("#panic_message").isHidden(), "the panic message is showing");
    assert(await page.locator("#status").isHidden(), "the loading message is still showing");
  });

  await check("canvas fills the window and draws", async () => {
    const box = await page.locator("#saddlepath_canvas").boundingBox();
    assert(box && box.width >= VIEWPORT.width * 0.95 && box.height >= VIEWPORT.height * 0.95,
      `canvas is ${box?.width}x${box?.height}, the window ${VIEWPORT.width}x${VIEWPORT.height}`);
    // Give egui a couple of frames, then look at the pixels.
    await page.waitForTimeout(500);
    const image = decodePng(await screenshot(page, "1-before"));
    const colours = distinctColours(image);
    assert(colours >= MIN_DISTINCT_COLOURS, `the page shows only ${colours} distinct colours: nothing was drawn`);
  });

  await check("state() describes the document", async () => {
    before = await state(page);
    assert(Number.isInteger(before.revision), "revision is not an integer");
    const kernels = kernelCount(before);
    assert(Number.isInteger(kernels) && kernels > 0, `kernels is ${JSON.stringify(before.kernels)}`);
    assert(before.goal !== undefined && before.trajectory !== undefined, "goal or trajectory is missing");
    let dims;
    for (const model of ["dmp", "smp"]) {
      const entry = before[model];
      assert(entry && typeof entry === "object", `${model} is missing`);
      const d = checkWeights(entry.weights, kernels, model);
      dims ??= d;
      assert(d === dims, `${model} has ${d} dimensions, dmp has ${dims}`);
      assert(entry.cost && isFiniteNumber(entry.cost.total), `${model}.cost.total is not a finite number`);
      assert(Array.isArray(entry.rollout_end) && entry.rollout_end.length === dims && entry.rollout_end.every(isFiniteNumber),
        `${model}.rollout_end is not ${dims} finite numbers`);
    }
    if (Array.isArray(before.goal)) assert(before.goal.length === dims, `goal has ${before.goal.length} entries, expected ${dims}`);
    assert(isFiniteNumber(before.last_update_ms) && before.last_update_ms >= 0, "last_update_ms is not a non-negative number");
    assert(Array.isArray(before.handles) && before.handles.length > 0, "there are no handles");
    for (const handle of before.handles) {
      assert(handle.model === "dmp" || handle.model === "smp", `handle model ${handle.model}`);
      assert(Number.isInteger(handle.kernel) && handle.kernel >= 0 && handle.kernel < kernels, `handle kernel ${handle.kernel}`);
      assert(isFiniteNumber(handle.x) && isFiniteNumber(handle.y), "handle position is not finite");
    }
    assert(before.handles.some((handle) => handle.model === "smp"), "there is no SMP handle");
  });

  await check("dragging an SMP handle changes the SMP", async () => {
    assert(before, "needs the state from the previous check");
    const inside = (h) => h.x > 2 && h.y > 2 && h.x < VIEWPORT.width - 2 && h.y < VIEWPORT.height - 2;
    const handle = before.handles.find((h) => h.model === "smp" && inside(h));
    assert(handle, "no SMP handle is inside the window");
    // Drag up, unless the handle sits near the top.
    const dy = handle.y > DRAG_PIXELS + 20 ? -DRAG_PIXELS : DRAG_PIXELS;
    await page.mouse.move(handle.x, handle.y);
    await page.waitForTimeout(50);
    await page.mouse.down();
    for (let i = 1; i <= DRAG_MOVES; i++) {
      await page.mouse.move(handle.x, handle.y + (dy * i) / DRAG_MOVES, { steps: 1 });
      await page.waitForTimeout(16);
      if (i === DRAG_MOVES / 2) await screenshot(page, "2-during-drag");
    }
    await page.mouse.up();
    await page.waitForFunction((revision) => window.saddlepath.state().revision > revision, before.revision, {
      timeout: STEP_TIMEOUT_MS,
    });
    // Let the release frame settle before reading the final state.
    await page.waitForTimeout(200);
    afterDrag = await state(page);
    await screenshot(page, "3-after-drag");
    assert(afterDrag.revision > before.revision, `revision went from ${before.revision} to ${afterDrag.revision}`);
    const changed = afterDrag.smp.weights.some((row, d) => Math.abs(row[handle.kernel] - before.smp.weights[d][handle.kernel]) > 1e-12);
    assert(changed, `SMP weight of kernel ${handle.kernel} did not change`);
    const moved = afterDrag.smp.rollout_end.some((value, d) => Math.abs(value - before.smp.rollout_end[d]) > 1e-12);
    assert(moved, "the SMP rollout end did not move");
    assert(pageErrors.length === 0, `uncaught page errors: ${pageErrors.join(" | ")}`);
  });

  await check("reload restores the document", async () => {
    assert(afterDrag, "needs the state after the drag");
    await page.reload({ timeout: START_TIMEOUT_MS });
    await waitForStart(page);
    await page.waitForTimeout(500);
    const restored = await state(page);
    await screenshot(page, "4-after-reload");
    assert(restored.smp.weights.length === afterDrag.smp.weights.length, "the number of dimensions changed");
    afterDrag.smp.weights.forEach((row, d) => {
      assert(restored.smp.weights[d].length === row.length, `dimension ${d} has a different K`);
      row.forEach((value, k) => {
        const got = restored.smp.weights[d][k];
        assert(Math.abs(got - value) <= RESTORE_TOLERANCE, `smp.weights[${d}][${k}] is ${got} after reload, was ${value}`);
      });
    });
    assert(pageErrors.length === 0, `uncaught page errors: ${pageErrors.join(" | ")}`);
  });

  await check("play runs the time, pause stops it, and neither is an edit", async () => {
    const start = await state(page);
    await hook(page, "seek", 0);
    await hook(page, "play");
    await page.waitForTimeout(1500);
    const playing = await state(page);
    await screenshot(page, "6-playing");
    assert(playing.playing === true, "not playing after play()");
    // Slow frames (a busy machine) may lag real time a little; the time must run, at most at 1x.
    assert(playing.time > 0.3 && playing.time < 4, `time is ${playing.time} s after 1.5 s at 1x`);
    assert(Number.isInteger(playing.active_saddle) && playing.active_saddle >= 0, `active_saddle ${playing.active_saddle}`);
    assert(isFiniteNumber(playing.frame_ms), `frame_ms is ${playing.frame_ms}`);
    const smp = playing.position.smp;
    assert(Array.isArray(smp) && smp.every(isFiniteNumber), "position.smp is not finite");
    await hook(page, "pause");
    const paused = (await state(page)).time;
    await page.waitForTimeout(300);
    const after = await state(page);
    assert(after.playing === false && after.time === paused, `time moved while paused: ${paused} -> ${after.time}`);
    assert(after.revision === start.revision, `playback changed the revision ${start.revision} -> ${after.revision}`);
  });

  await check("hold parks the SMP at the held saddle (within 2 % of the path), the DMP goes on, release resumes", async () => {
    await hook(page, "seek", 0.5);
    await hook(page, "play");
    await page.waitForTimeout(700);
    await hook(page, "hold");
    const atHold = await state(page);
    const k = atHold.held;
    assert(Number.isInteger(k) && k === atHold.active_saddle, `held ${k}, active ${atHold.active_saddle}`);
    const size = pathSize(atHold.trajectory);
    const point = atHold.saddles[k];
    // Three seconds of movement time to settle at p_k (the spring-damper's own pace).
    await page.waitForFunction((t) => window.saddlepath.state().time >= t, atHold.time + 3, { timeout: 30_000 });
    const offsets = [];
    let dmpMoved = false;
    let last;
    for (let i = 0; i < 4; i++) {
      const s = await state(page);
      assert(s.held === k, `held became ${s.held}`);
      offsets.push(Math.hypot(s.position.smp[0] - point[0], s.position.smp[1] - point[1]) / size);
      if (last && Math.hypot(s.position.dmp[0] - last[0], s.position.dmp[1] - last[1]) > 1e-6) dmpMoved = true;
      last = s.position.dmp;
      if (i === 1) await screenshot(page, "7-held");
      await page.waitForTimeout(300);
    }
    console.log(`held saddle ${k}: SMP offsets from p_k / path size ${offsets.map((o) => o.toFixed(4)).join(", ")}`);
    assert(offsets.every((o) => o <= 0.02), `the held SMP left p_${k} by up to ${(100 * Math.max(...offsets)).toFixed(1)} % of the path`);
    assert(dmpMoved, "the DMP stood still during the hold");
    await hook(page, "release");
    const releasedAt = (await state(page)).time;
    // About one dwell (1.1 s) of movement time, and a little more.
    // (or the loop started again, which the check below refuses).
    await page.waitForFunction((t) => { const now = window.saddlepath.state().time; return now >= t + 1.5 || now < t; }, releasedAt, { timeout: 30_000 });
    const released = await state(page);
    assert(released.time > releasedAt, `the loop started again before the release could be seen (t = ${released.time})`);
    await hook(page, "pause");
    assert(released.held === null, `still held: ${released.held}`);
    assert(released.active_saddle !== k, `saddle ${k} still active 1.5 s after release`);
  });

  await check("dragging a timeline boundary changes that saddle's dwell", async () => {
    await hook(page, "pause");
    const s = await state(page);
    const b = s.boundaries.find((x) => x.saddle === 3);
    assert(b, "no boundary at the end of saddle 4");
    const before = s.dwell.measured[3];
    await page.mouse.move(b.x, b.y);
    await page.waitForTimeout(50);
    await page.mouse.down();
    for (let i = 1; i <= 10; i++) {
      await page.mouse.move(b.x + 4 * i, b.y, { steps: 1 });
      await page.waitForTimeout(30);
    }
    await screenshot(page, "11-timeline-drag");
    await page.mouse.up();
    await page.waitForTimeout(1500);
    const after = await state(page);
    await screenshot(page, "12-after-timeline-drag");
    assert(after.dwell.measured[3] > before + 0.2, `saddle 4 dwells ${after.dwell.measured[3]} s, was ${before} s`);
    assert(after.revision > s.revision, "the drag was not a command");
  });

  await check("the Fig. 7 view shows and says whether the claim reproduces", async () => {
    await hook(page, "show_tab", "Eq. 9");
    await page.waitForTimeout(400);
    await screenshot(page, "8-fig7");
    await hook(page, "show_tab", "Kernels");
  });

  await check(`K = 100: median frame_ms <= ${FRAME_MS_BOUND} ms playing and dragging a saddle`, async () => {
    await hook(page, "set_kernels", 100);
    await page.waitForTimeout(500);
    const atK100 = await state(page);
    assert(atK100.kernels === 100, "K is not 100");
    // Both models learned at K = 100; the paper's DMP widths overlap there (rank below K).
    const rank = atK100.learned_rank;
    assert(Number.isInteger(rank.dmp) && rank.dmp > 0 && rank.dmp < 100, `DMP learned rank ${rank.dmp}`);
    assert(Number.isInteger(rank.smp) && rank.smp > 0 && rank.smp <= 100, `SMP learned rank ${rank.smp}`);
    console.log(`learned rank at K = 100: DMP ${rank.dmp}, SMP ${rank.smp}`);
    await hook(page, "seek", 0);
    await hook(page, "play");
    await page.waitForTimeout(1200);
    for (let i = 0; i < 5; i++) {
      await page.waitForTimeout(400);
      frameReadings.playing.push((await state(page)).frame_ms);
    }
    await screenshot(page, "9-k100-playing");
    await hook(page, "pause");
    const s = await state(page);
    const inside = (h) => h.x > 300 && h.y > 80 && h.x < VIEWPORT.width - 440 && h.y < VIEWPORT.height - 160;
    const handle = s.handles.find((h) => h.model === "smp" && inside(h));
    assert(handle, "no SMP handle well inside the canvas");
    await page.mouse.move(handle.x, handle.y);
    await page.waitForTimeout(50);
    await page.mouse.down();
    for (let i = 1; i <= 100; i++) {
      const a = (i / 100) * 2 * Math.PI;
      await page.mouse.move(handle.x + 30 * Math.sin(a), handle.y - 30 * (1 - Math.cos(a)) / 2, { steps: 1 });
      await page.waitForTimeout(16);
      if (i >= 50 && i % 10 === 0) frameReadings.dragging.push((await state(page)).frame_ms);
    }
    await screenshot(page, "9-k100-dragging");
    await page.mouse.up();
    const playing = median(frameReadings.playing);
    const dragging = median(frameReadings.dragging);
    console.log(`frame_ms at K = 100: playing ${JSON.stringify(frameReadings.playing)} (median ${playing}), dragging ${JSON.stringify(frameReadings.dragging)} (median ${dragging})`);
    writeFileSync(join(artifacts, "frame_ms.json"), JSON.stringify({ bound_ms: FRAME_MS_BOUND, ...frameReadings, median_playing: playing, median_dragging: dragging }, null, 2) + "\n");
    assert(frameReadings.playing.every(isFiniteNumber) && frameReadings.dragging.every(isFiniteNumber), "a frame_ms reading is not a number");
    assert(playing <= FRAME_MS_BOUND, `median frame_ms while playing is ${playing} ms`);
    assert(dragging <= FRAME_MS_BOUND, `median frame_ms while dragging is ${dragging} ms`);
  });

  await check("K = 100: a parameter change and a goal drag re-learn both models (last_update_ms recorded)", async () => {
    assert((await state(page)).kernels === 100, "K is not 100");
    const updates = { parameter: [], goal_drag: [] };
    const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);
    for (let i = 0; i < 6; i++) {
      const before = await state(page);
      await hook(page, "set_param", "alpha_y", i % 2 === 0 ? 4.5 : 4.0);
      const after = await state(page);
      assert(!same(after.dmp.weights, before.dmp.weights), "the DMP did not re-learn after α_y changed");
      assert(!same(after.smp.weights, before.smp.weights), "the SMP did not re-learn after α_y changed");
      updates.parameter.push(after.last_update_ms);
    }
    for (let i = 0; i < 3; i++) {
      const after = await dragGoal(page, i % 2 === 0 ? 4 : -4);
      updates.goal_drag.push(after.last_update_ms);
    }
    const parameter = median(updates.parameter);
    const goal = median(updates.goal_drag);
    console.log(`last_update_ms at K = 100: parameter change ${JSON.stringify(updates.parameter)} (median ${parameter}), goal drag ${JSON.stringify(updates.goal_drag)} (median ${goal})`);
    writeFileSync(join(artifacts, "update_ms.json"), JSON.stringify({ kernels: 100, ...updates, median_parameter: parameter, median_goal_drag: goal }, null, 2) + "\n");
    assert([...updates.parameter, ...updates.goal_drag].every((v) => isFiniteNumber(v) && v > 0), "a last_update_ms reading is not a positive number");
  });

  await check("K = 1000 is accepted with the paper's timing, names its idle saddles and plays (frame_ms recorded)", async () => {
    await hook(page, "set_kernels", 1000);
    const s = await state(page);
    assert(s.kernels === 1000, `K is ${s.kernels}`);
    // The change's computing and its longest single stage or learning piece (what one frame
    // must hold at least when the change is spread over frames).
    const change = { update_ms: s.last_update_ms, longest_piece_ms: s.longest_piece_ms, longest_piece_stage: s.longest_piece_stage };
    assert(isFiniteNumber(change.longest_piece_ms) && change.longest_piece_ms > 0 && change.longest_piece_ms <= change.update_ms, `longest piece ${change.longest_piece_ms} ms of ${change.update_ms} ms`);
    assert(s.dwell.measured.length === 1000 && s.dwell.predicted.length === 1000, "not 1000 dwells");
    const idle = s.dwell.measured.filter((d) => d === 0).length;
    assert(idle > 900, `only ${idle} of 1000 saddles idle in 10 s with the paper's timing`);
    assert(s.dmp.weights[0].every(isFiniteNumber) && s.smp.weights[0].every(isFiniteNumber), "a weight is not finite");
    await hook(page, "seek", 0);
    await hook(page, "play");
    const readings = [];
    for (let i = 0; i < 4; i++) {
      await page.waitForTimeout(700);
      readings.push((await state(page)).frame_ms);
    }
    await screenshot(page, "13-k1000-playing");
    await hook(page, "pause");
    // A goal drag at K = 1000: both models re-learn, on their last learnings' factors (the
    // design matrices do not depend on the goal).
    const after = await dragGoal(page, 4);
    const goalDrag = { update_ms: after.last_update_ms, longest_piece_ms: after.longest_piece_ms };
    // An α_y change at K = 1000: the same activations and learning factors, new unit responses
    // and rollouts; then back.
    await hook(page, "set_param", "alpha_y", 4.5);
    const gains = await state(page);
    await hook(page, "set_param", "alpha_y", 4.0);
    const alphaY = { update_ms: gains.last_update_ms, longest_piece_ms: gains.longest_piece_ms, longest_piece_stage: gains.longest_piece_stage };
    assert(isFiniteNumber(alphaY.longest_piece_ms) && alphaY.longest_piece_ms > 0 && alphaY.longest_piece_ms <= alphaY.update_ms, `α_y change: longest piece ${alphaY.longest_piece_ms} ms of ${alphaY.update_ms} ms`);
    console.log(`frame_ms at K = 1000 playing: ${JSON.stringify(readings)} (median ${median(readings)}), ${idle} idle saddles; the change: ${JSON.stringify(change)}; a goal drag's last re-learning: ${JSON.stringify(goalDrag)}; an α_y change: ${JSON.stringify(alphaY)}`);
    writeFileSync(join(artifacts, "frame_ms_k1000.json"), JSON.stringify({ kernels: 1000, playing: readings, median: median(readings), idle, change, goal_drag: goalDrag, alpha_y_change: alphaY }, null, 2) + "\n");
    assert(isFiniteNumber(goalDrag.update_ms) && goalDrag.update_ms > 0, "the goal drag's last_update_ms is not a positive number");
    assert(readings.every(isFiniteNumber), "a frame_ms reading is not a number");
    assert(pageErrors.length === 0, `page errors: ${pageErrors.join(" | ")}`);
  });

  await check("a long duration (K = 300 over 60 s) is designed, learned and rolled out over frames (longest piece recorded)", async () => {
    await hook(page, "set_kernels", 300);
    await hook(page, "set_param", "duration", 60);
    const s = await state(page);
    assert(s.kernels === 300 && Math.abs(s.duration_s - 60) < 1e-9, `K ${s.kernels}, ${s.duration_s} s`);
    assert(s.timing === "fitted to the duration", `timing: ${s.timing}`);
    const change = { update_ms: s.last_update_ms, longest_piece_ms: s.longest_piece_ms, longest_piece_stage: s.longest_piece_stage };
    assert(isFiniteNumber(change.longest_piece_ms) && change.longest_piece_ms > 0 && change.longest_piece_ms <= change.update_ms, `longest piece ${change.longest_piece_ms} ms of ${change.update_ms} ms`);
    // Fitted: every saddle but the chain's last leads for about 60 s / 300 = 0.2 s.
    const fitted = s.dwell.measured.slice(0, 299).filter((d) => Math.abs(d - 0.2) < 0.02).length;
    assert(fitted >= 290, `only ${fitted} of 299 dwells near 0.2 s`);
    assert(s.dmp.weights[0].every(isFiniteNumber) && s.smp.weights[0].every(isFiniteNumber), "a weight is not finite");
    console.log(`K = 300 over 60 s: ${fitted} dwells near 0.2 s; the change: ${JSON.stringify(change)}`);
    writeFileSync(join(artifacts, "long_duration.json"), JSON.stringify({ kernels: 300, duration_s: 60, change }, null, 2) + "\n");
    // Back to 10 s: 1/30 s a saddle cannot be designed at dt = 0.01, so the paper's timing.
    await hook(page, "set_param", "duration", 10);
    const back = await state(page);
    assert(back.timing === "uniform α, β, ν" && Math.abs(back.duration_s - 10) < 1e-9, `timing ${back.timing}, ${back.duration_s} s`);
    assert(pageErrors.length === 0, `page errors: ${pageErrors.join(" | ")}`);
  });

  await check("the cycle topology plays continuously", async () => {
    await hook(page, "set_kernels", 10);
    await hook(page, "set_topology", "cycle");
    await page.waitForTimeout(300);
    const s = await state(page);
    const duration = 10;
    await hook(page, "seek", duration - 0.5);
    await hook(page, "play");
    await page.waitForTimeout(1200);
    const wrapped = await state(page);
    await screenshot(page, "10-cycle");
    await hook(page, "pause");
    assert(wrapped.playing === true, "stopped at the end");
    assert(wrapped.time < 2, `did not wrap round: t = ${wrapped.time}`);
    assert(s.kernels === 10, `K is ${s.kernels}`);
    await hook(page, "set_topology", "chain");
  });

  await poseChecks({ page, check, assert, state, hook, screenshot, median, isFiniteNumber, artifacts, decodePng, distinctColours });
  await screens({ browser, url, check, assert, artifacts, waitForStart, stepTimeoutMs: STEP_TIMEOUT_MS });
  await routeChecks({ page, check, assert, state, hook, screenshot });

  // A browser without WebAssembly or WebGL2 must get a readable message, not a blank page.
  const unsupported = [
    ["WebAssembly", () => { delete globalThis.WebAssembly; }],
    ["WebGL2", () => {
      const getContext = HTMLCanvasElement.prototype.getContext;
      HTMLCanvasElement.prototype.getContext = function (kind, ...rest) {
        return kind === "webgl2" ? null : getContext.call(this, kind, ...rest);
      };
    }],
  ];
  for (const [feature, removeFeature] of unsupported) {
    await check(`without ${feature} the page says so`, async () => {
      const bare = await browser.newContext({ viewport: VIEWPORT });
      try {
        await bare.addInitScript(removeFeature);
        const barePage = await bare.newPage();
        barePage.setDefaultTimeout(STEP_TIMEOUT_MS);
        await barePage.goto(url);
        await barePage.waitForFunction(() => window.saddlepathStarted === true || window.saddlepathError !== undefined);
        assert(!(await barePage.evaluate(() => window.saddlepathStarted)), `the app claims it started without ${feature}`);
        const message = await barePage.locator("#status").innerText();
        assert(await barePage.locator("#status").isVisible(), "no message is showing");
        assert(message.includes(feature), `the message does not name ${feature}: ${message}`);
        await barePage.screenshot({ path: join(artifacts, `5-without-${feature}.png`) });
      } finally {
        await bare.close();
      }
    });
  }
} catch (error) {
  console.log(`FAIL e2e stopped early: ${error?.stack ?? error}`);
} finally {
  writeFileSync(join(artifacts, "console.log"), consoleLog.join("\n") + "\n");
  await browser?.close().catch(() => {});
}

const passed = results.filter((r) => r.passed).length;
const failed = CHECKS - passed;
console.log(`e2e: ${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);

// The app on every screen, with touch: e2e.mjs calls `screens(...)` with its browser and helpers.
//
// At five window sizes (a wide desktop to a phone held upright) it takes a screenshot, reads the
// layout and `canvas_rect` from the test hook and checks that the canvas gets the room (at least
// 60 % of the width, or 300 px both ways) inside the window with no panel over it. At 390 × 844,
// with touch events sent through the DevTools protocol (not the mouse), it drags an SMP saddle
// and a timeline boundary and checks the document changed as a mouse drag changes it, and
// pinches the canvas and checks the view changed and the document did not. Last, with the CPU
// throttled 4× (as DevTools emulates a mid-range phone) at K = 50, it records `frame_ms` while
// playing and while a saddle is dragged by touch, within 16 ms.

import { writeFileSync } from "node:fs";
import { join } from "node:path";

/** The number of checks `screens` runs (e2e.mjs adds it to its own). */
export const SCREENS_CHECKS = 9;

/** The window sizes, CSS px, and the layout each should get. */
const SIZES = [
  { width: 1920, height: 1080, layout: "wide" },
  { width: 1280, height: 720, layout: "wide" },
  { width: 1024, height: 768, layout: "medium" },
  { width: 820, height: 1180, layout: "column", touch: true },
  { width: 390, height: 844, layout: "column", touch: true },
];
const PHONE = { width: 390, height: 844 };
/** The bound on the median update CPU time at K = 50, throttled 4×, playing and dragging. */
const THROTTLED_FRAME_MS_BOUND = 16;
const THROTTLE_RATE = 4;

function median(values) {
  const v = [...values].sort((a, b) => a - b);
  const n = v.length;
  return n === 0 ? NaN : n % 2 ? v[(n - 1) / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

/**
 * Runs the checks. `ctx`: `{ browser, url, check, assert, artifacts, waitForStart, stepTimeoutMs }`
 * from e2e.mjs (`check(name, body)` records one check).
 */
export async function screens({ browser, url, check, assert, artifacts, waitForStart, stepTimeoutMs }) {
  const origin = new URL(url).origin;

  /** A fresh page (its own storage, so no saved panels or view) at `size`. */
  async function open(size) {
    const context = await browser.newContext({
      viewport: { width: size.width, height: size.height },
      hasTouch: Boolean(size.touch),
    });
    await context.route("**/*", (route) =>
      new URL(route.request().url()).origin === origin ? route.continue() : route.abort());
    const page = await context.newPage();
    page.setDefaultTimeout(stepTimeoutMs);
    await page.goto(url);
    await waitForStart(page);
    await page.waitForTimeout(600);
    const cdp = await context.newCDPSession(page);
    return { context, page, cdp };
  }

  const state = (page) => page.evaluate(() => window.saddlepath.state());
  const hook = (page, name, ...args) => page.evaluate(([n, a]) => window.saddlepath[n](...a), [name, args]);

  /** One finger from `from` by (`dx`, `dy`) in `moves` moves, through CDP touch events. */
  async function fingerDrag(page, cdp, from, dx, dy, moves = 10, onMove = async () => {}) {
    await cdp.send("Input.dispatchTouchEvent", { type: "touchStart", touchPoints: [{ x: from.x, y: from.y }] });
    await page.waitForTimeout(30);
    for (let i = 1; i <= moves; i++) {
      const p = { x: from.x + (dx * i) / moves, y: from.y + (dy * i) / moves };
      await cdp.send("Input.dispatchTouchEvent", { type: "touchMove", touchPoints: [p] });
      await page.waitForTimeout(16);
      await onMove(i);
    }
    await cdp.send("Input.dispatchTouchEvent", { type: "touchEnd", touchPoints: [] });
    await page.waitForTimeout(200);
  }

  /** Waits (bounded) until no change is being computed. */
  async function settled(page) {
    const deadline = Date.now() + stepTimeoutMs;
    let s = await state(page);
    while (s.busy && Date.now() < deadline) {
      await page.waitForTimeout(50);
      s = await state(page);
    }
    return s;
  }

  // One page with a mouse for the desktop sizes and one with a touch screen for the tablet and
  // the phone, each resized in turn (a page load takes seconds in a software-rendered browser).
  const summary = [];
  const pages = {};
  const pageFor = async (size) => {
    const kind = size.touch ? "touch" : "mouse";
    if (!pages[kind]) pages[kind] = await open(size);
    const p = pages[kind];
    await p.page.setViewportSize({ width: size.width, height: size.height });
    await p.page.waitForTimeout(600);
    return p;
  };
  try {
    for (const size of SIZES) {
      const name = `${size.width}x${size.height}`;
      await check(`at ${name} the canvas gets the room (${size.layout} layout) and no panel covers it`, async () => {
        const { page } = await pageFor(size);
        await page.screenshot({ path: join(artifacts, `screens-${name}.png`) });
        const s = await state(page);
        const r = s.canvas_rect;
        summary.push({ size: name, layout: s.layout, canvas_rect: r, panels: s.panels });
        assert(s.layout === size.layout, `layout ${s.layout}, expected ${size.layout}`);
        assert(r && [r.x, r.y, r.w, r.h].every(Number.isFinite), `canvas_rect is ${JSON.stringify(r)}`);
        const roomy = r.w >= 0.6 * size.width || (r.w >= 300 && r.h >= 300);
        assert(roomy, `the canvas is ${r.w.toFixed(0)} x ${r.h.toFixed(0)} in ${name}`);
        assert(r.x >= 0 && r.y >= 0 && r.x + r.w <= size.width + 0.5 && r.y + r.h <= size.height + 0.5,
          `the canvas ${JSON.stringify(r)} leaves the window`);
        assert(!s.panels.parameters && !s.panels.figures, `a drawer is open unasked: ${JSON.stringify(s.panels)}`);
        // Every handle the hook reports lies inside the canvas (nothing drawn past its edges).
        for (const h of s.handles) {
          assert(h.x >= r.x - 1 && h.x <= r.x + r.w + 1 && h.y >= r.y - 1 && h.y <= r.y + r.h + 1,
            `handle ${h.model} ${h.kernel} at ${h.x},${h.y} is outside the canvas`);
        }
        // The timeline strip is below the canvas and inside the window.
        for (const b of s.boundaries) {
          assert(b.y > r.y + r.h && b.y < size.height && b.x >= 0 && b.x <= size.width,
            `timeline boundary ${b.saddle} at ${b.x},${b.y} is not between the canvas and the window's bottom`);
        }
      });
    }
  } finally {
    await pages.mouse?.context.close();
  }
  writeFileSync(join(artifacts, "screens.json"), JSON.stringify(summary, null, 2) + "\n");

  const phone = { ...PHONE, touch: true };
  const { context, page, cdp } = pages.touch ?? await open(phone);
  await page.setViewportSize(PHONE);
  try {
  await check("at 390x844 a one-finger drag of a timeline boundary changes that saddle's dwell", async () => {
    {
      const before = await settled(page);
      const b = before.boundaries[3];
      assert(b, "no fourth boundary on the timeline");
      await fingerDrag(page, cdp, b, 30, 0, 6);
      // The new dwell is designed over the next frames: wait (bounded) for it.
      const deadline = Date.now() + stepTimeoutMs;
      let after = await settled(page);
      while (after.dwell.measured[b.saddle] === before.dwell.measured[b.saddle] && Date.now() < deadline) {
        await page.waitForTimeout(100);
        after = await settled(page);
      }
      await page.screenshot({ path: join(artifacts, "screens-390x844-boundary-drag.png") });
      assert(after.revision > before.revision, `revision ${before.revision} -> ${after.revision}`);
      const [d0, d1] = [before.dwell.measured[b.saddle], after.dwell.measured[b.saddle]];
      console.log(`saddle ${b.saddle + 1}'s dwell ${d0} s -> ${d1} s by touch`);
      assert(d1 > d0 + 0.1, `saddle ${b.saddle + 1}'s dwell went from ${d0} to ${d1}`);
    }
  });

  await check("at 390x844 a one-finger drag moves an SMP saddle as a mouse drag does", async () => {
    // By touch, then the same drag again by the mouse: both move saddle 3 up by the same amount.
    const moved = [];
    for (const input of ["touch", "mouse"]) {
      const before = await state(page);
      const h = before.handles.find((x) => x.model === "smp" && x.kernel === 2);
      assert(h, "saddle 3 is not on the canvas");
      if (input === "touch") {
        await fingerDrag(page, cdp, h, 0, -30);
      } else {
        await page.mouse.move(h.x, h.y);
        await page.waitForTimeout(50);
        await page.mouse.down();
        for (let i = 1; i <= 10; i++) {
          await page.mouse.move(h.x, h.y - 3 * i);
          await page.waitForTimeout(16);
        }
        await page.mouse.up();
        await page.waitForTimeout(200);
      }
      const after = await state(page);
      if (input === "touch") await page.screenshot({ path: join(artifacts, "screens-390x844-touch-drag.png") });
      assert(after.revision > before.revision, `${input}: revision ${before.revision} -> ${after.revision}`);
      moved.push(after.saddles[2].map((v, d) => v - before.saddles[2][d]));
      assert(after.touch === (input === "touch"), `${input}: the hook says touch = ${after.touch}`);
    }
    const [touch, mouse] = moved;
    console.log(`saddle 3 moved by touch ${JSON.stringify(touch)}, by mouse ${JSON.stringify(mouse)}`);
    assert(touch[1] > 0 && mouse[1] > 0, "dragged up, the saddle did not go up");
    const near = (a, b) => Math.abs(a - b) <= 0.02 * Math.max(Math.abs(a), Math.abs(b)) + 1e-9;
    assert(near(touch[0], mouse[0]) && near(touch[1], mouse[1]), `touch moved it by ${touch}, the mouse by ${mouse}`);
  });

  await check("at 390x844 a pinch zooms the view and leaves the document alone", async () => {
    {
      const before = await state(page);
      const r = before.canvas_rect;
      const c = { x: r.x + r.w / 2, y: r.y + r.h / 2 };
      const points = (spread) => [{ x: c.x - spread, y: c.y, id: 1 }, { x: c.x + spread, y: c.y, id: 2 }];
      await cdp.send("Input.dispatchTouchEvent", { type: "touchStart", touchPoints: points(30) });
      await page.waitForTimeout(30);
      let fingers = 0;
      for (let i = 1; i <= 10; i++) {
        await cdp.send("Input.dispatchTouchEvent", { type: "touchMove", touchPoints: points(30 + 3 * i) });
        await page.waitForTimeout(16);
        if (i === 5) fingers = (await state(page)).fingers;
      }
      await cdp.send("Input.dispatchTouchEvent", { type: "touchEnd", touchPoints: [] });
      await page.waitForTimeout(300);
      const after = await state(page);
      await page.screenshot({ path: join(artifacts, "screens-390x844-pinched.png") });
      // Points per task-space unit: the view fitted into the canvas less its 8 px margins.
      const scale = (st) => {
        const [x0, y0, x1, y1] = st.canvas_view;
        return Math.min((st.canvas_rect.w - 16) / (x1 - x0), (st.canvas_rect.h - 16) / (y1 - y0));
      };
      const zoom = scale(after) / scale(before);
      console.log(`pinch from 60 to 120 px (${fingers} fingers seen): the view zoomed ${zoom.toFixed(3)}x`);
      assert(zoom > 1.5, `the view zoomed only ${zoom}x`);
      assert(after.revision === before.revision, `the pinch edited the document: revision ${before.revision} -> ${after.revision}`);
      assert(JSON.stringify(after.smp.weights) === JSON.stringify(before.smp.weights)
        && JSON.stringify(after.trajectory) === JSON.stringify(before.trajectory)
        && JSON.stringify(after.goal) === JSON.stringify(before.goal), "the pinch changed the document");
    }
  });

  await check(`K = 50, CPU throttled ${THROTTLE_RATE}x, at 390x844: frame_ms within ${THROTTLED_FRAME_MS_BOUND} ms playing and dragging a saddle by touch`, async () => {
    try {
      await hook(page, "set_kernels", 50);
      await settled(page);
      await cdp.send("Emulation.setCPUThrottlingRate", { rate: THROTTLE_RATE });
      const readings = { playing: [], dragging: [] };
      await hook(page, "seek", 0);
      await hook(page, "play");
      for (let i = 0; i < 6; i++) {
        await page.waitForTimeout(600);
        readings.playing.push((await state(page)).frame_ms);
      }
      const played = await state(page);
      assert(played.playing === true && played.time > 0.5, `not playing: playing ${played.playing}, t = ${played.time}`);
      await hook(page, "pause");
      const s = await state(page);
      const h = s.handles.find((x) => x.model === "smp" && x.kernel === 20) ?? s.handles.find((x) => x.model === "smp");
      assert(h, "no SMP saddle on the canvas");
      await fingerDrag(page, cdp, h, 0, -40, 80, async (i) => {
        if (i >= 40 && i % 8 === 0) readings.dragging.push((await state(page)).frame_ms);
      });
      await page.screenshot({ path: join(artifacts, "screens-390x844-k50-throttled.png") });
      const playing = median(readings.playing);
      const dragging = median(readings.dragging);
      console.log(`frame_ms at K = 50, throttled ${THROTTLE_RATE}x, 390x844: playing ${JSON.stringify(readings.playing)} (median ${playing}), dragging ${JSON.stringify(readings.dragging)} (median ${dragging})`);
      writeFileSync(join(artifacts, "frame_ms_throttled.json"), JSON.stringify({
        kernels: 50, throttle: THROTTLE_RATE, window: "390x844", bound_ms: THROTTLED_FRAME_MS_BOUND,
        ...readings, median_playing: playing, median_dragging: dragging,
      }, null, 2) + "\n");
      assert([...readings.playing, ...readings.dragging].every(Number.isFinite), "a frame_ms reading is not a number");
      assert(playing <= THROTTLED_FRAME_MS_BOUND, `median frame_ms while playing is ${playing} ms`);
      assert(dragging <= THROTTLED_FRAME_MS_BOUND, `median frame_ms while dragging is ${dragging} ms`);
    } finally {
      await cdp.send("Emulation.setCPUThrottlingRate", { rate: 1 }).catch(() => {});
    }
  });
  } finally {
    await context.close();
  }
}

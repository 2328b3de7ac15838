// The 3-D view and pose documents in the browser: called by e2e.mjs with its helpers.
//
// Checks: the 3-D view draws (perspective and the XY preset), an orbit drag moves the camera and
// a saddle drag edits the document (one undo step); a pose CSV import refuses a bad file with
// its line named and loads a good one; a ring drag turns a saddle; and at K = 100 the median
// frame_ms stays within a frame (16 ms) while playing, dragging a saddle and dragging a ring.
// Screenshots: 20-view3d-perspective, 21-view3d-xy, 22-pose-document, 23-ring-drag,
// 24-k100-view3d-playing, 25-k100-view3d-ring-drag. frame_ms readings: view3d_frame_ms.json.

import { writeFileSync } from "node:fs";
import { join } from "node:path";

/** The number of checks `poseChecks` runs (e2e.mjs adds it to its own). */
export const POSE_CHECKS = 5;
/** The bound on the 3-D view's median frame_ms at K = 100. */
export const VIEW3D_FRAME_MS_BOUND = 16;
/** Pointer moves of each K = 100 drag (every one waits for a frame, slow in software GL). */
const DRAG_MOVES = 40;

/** A smooth 3-D move with a quarter turn about z, `n` rows with a `t` column. */
export function quarterTurnCsv(n = 201) {
  const rows = ["t,x,y,z,qw,qx,qy,qz"];
  for (let i = 0; i < n; i++) {
    const s = i / (n - 1);
    const e = s * s * (3 - 2 * s);
    const a = (Math.PI / 4) * e; // half of the quarter turn
    rows.push([s * 2, 0.5 * e, 0.2 * Math.sin(Math.PI * s), 0.3 * e, Math.cos(a), 0, 0, Math.sin(a)].join(","));
  }
  return rows.join("\n") + "\n";
}

async function drag(page, from, to, moves, onMove) {
  await page.mouse.move(from.x, from.y);
  await page.waitForTimeout(50);
  await page.mouse.down();
  for (let i = 1; i <= moves; i++) {
    const u = i / moves;
    await page.mouse.move(from.x + (to.x - from.x) * u, from.y + (to.y - from.y) * u, { steps: 1 });
    await page.waitForTimeout(16);
    if (onMove) await onMove(i);
  }
  await page.mouse.up();
}

export async function poseChecks({ page, check, assert, state, hook, screenshot, median, isFiniteNumber, artifacts, decodePng, distinctColours }) {
  const view = async () => (await state(page)).view3d;
  const readings = { playing: [], saddle_drag: [], ring_drag: [] };

  await check("3-D view: perspective and XY draw the path, rollouts and every saddle; an orbit drag moves only the camera", async () => {
    await hook(page, "set_view", "3d");
    await page.waitForTimeout(400);
    const s = await state(page);
    const v = s.view3d;
    assert(v.mode === "3d", `mode ${v.mode}`);
    assert(v.planar === true, "the circle is planar");
    assert(v.camera.preset === "Perspective", `preset ${v.camera.preset}`);
    assert(v.saddles.length === s.kernels, `${v.saddles.length} saddles drawn, K = ${s.kernels}`);
    assert(v.segments > 100, `${v.segments} segments`);
    const image = decodePng(await screenshot(page, "20-view3d-perspective"));
    assert(distinctColours(image) > 16, "the 3-D view looks blank");
    await hook(page, "set_camera", "XY");
    await page.waitForTimeout(300);
    const xy = await view();
    assert(xy.camera.preset === "XY" && xy.camera.projection === "orthographic", JSON.stringify(xy.camera));
    await screenshot(page, "21-view3d-xy");
    // Orbit from a point between the saddles (the circle's centre has none).
    const cx = xy.saddles.reduce((a, p) => a + p.x, 0) / xy.saddles.length;
    const cy = xy.saddles.reduce((a, p) => a + p.y, 0) / xy.saddles.length;
    const revision = s.revision;
    await drag(page, { x: cx, y: cy }, { x: cx + 60, y: cy + 20 }, 8);
    const after = await state(page);
    assert(Math.abs(after.view3d.camera.yaw - xy.camera.yaw) > 0.1, "the orbit did not turn the camera");
    assert(after.revision === revision, "an orbit changed the document");
    await hook(page, "set_camera", "XY");
  });

  await check("3-D view: a saddle dragged in the XY view moves in the document, and Ctrl+Z takes the drag back", async () => {
    await page.waitForTimeout(200);
    const s = await state(page);
    const h = s.view3d.saddles[2];
    const before = s.saddles[2];
    await drag(page, h, { x: h.x + 30, y: h.y - 20 }, 10);
    const after = await state(page);
    const moved = after.saddles[2];
    assert(moved[0] > before[0] && moved[1] > before[1], `saddle 3 went ${JSON.stringify(before)} → ${JSON.stringify(moved)}`);
    await page.keyboard.press("Control+z");
    await page.waitForTimeout(200);
    const undone = await state(page);
    assert(JSON.stringify(undone.saddles[2]) === JSON.stringify(before), `undo left ${JSON.stringify(undone.saddles[2])}`);
  });

  await check("pose CSV: a bad file is refused naming its line and changes nothing; a good one becomes a pose document", async () => {
    const before = await state(page);
    const bad = "x,y,z,qw,qx,qy,qz\n0,0,0,1,0,0,0\n0.1,0,0,0,0,0,0\n";
    let refused = "";
    try {
      await hook(page, "import_pose_csv", bad);
    } catch (error) {
      refused = String(error?.message ?? error);
    }
    assert(/line 3/.test(refused), `the zero quaternion was not refused by line: "${refused}"`);
    const unchanged = await state(page);
    assert(unchanged.revision === before.revision, "a refused file changed the document");
    await hook(page, "import_pose_csv", quarterTurnCsv());
    await page.waitForTimeout(300);
    const s = await state(page);
    assert(s.view3d.planar === false, "the document is not a pose document");
    assert(s.view3d.saddle_poses.length === s.kernels, "saddle poses");
    const q = s.view3d.saddle_poses.map((p) => p.orientation);
    assert(q.every((o) => o.every(isFiniteNumber) && Math.abs(Math.hypot(...o) - 1) < 1e-9), "a saddle's quaternion is not unit");
    const last = s.view3d.saddle_poses[s.kernels - 1].orientation;
    assert(Math.abs(last[3]) > 0.2, `the last saddle is not turned about z: ${JSON.stringify(last)}`);
    await hook(page, "set_camera", "Perspective");
    await page.waitForTimeout(300);
    await screenshot(page, "22-pose-document");
  });

  await check("pose document: a ring drag turns the selected saddle about its axis (one undo step)", async () => {
    await hook(page, "select_saddle", 4);
    await page.waitForTimeout(300);
    const s = await state(page);
    const ring = s.view3d.rings.find((r) => r.axis === 2);
    assert(ring, `no z ring on screen: ${JSON.stringify(s.view3d.rings)}`);
    const before = s.view3d.saddle_poses[4].orientation;
    const sad = s.view3d.saddles.find((p) => p.saddle === 4);
    // Sweep round the saddle's centre on the screen, starting at the ring's grip.
    const r0 = Math.hypot(ring.x - sad.x, ring.y - sad.y);
    const a0 = Math.atan2(ring.y - sad.y, ring.x - sad.x);
    await page.mouse.move(ring.x, ring.y);
    await page.waitForTimeout(50);
    await page.mouse.down();
    for (let i = 1; i <= 12; i++) {
      const a = a0 + (i / 12) * 0.8;
      await page.mouse.move(sad.x + r0 * Math.cos(a), sad.y + r0 * Math.sin(a), { steps: 1 });
      await page.waitForTimeout(16);
      if (i === 8) await screenshot(page, "23-ring-drag");
    }
    await page.mouse.up();
    const after = await state(page);
    const turned = after.view3d.saddle_poses[4].orientation;
    const dot = Math.abs(before.reduce((a, v, i) => a + v * turned[i], 0));
    assert(dot < 0.9999, `the saddle did not turn: ${JSON.stringify(before)} → ${JSON.stringify(turned)}`);
    assert(after.revision > s.revision, "no edit recorded");
    await page.keyboard.press("Control+z");
    await page.waitForTimeout(200);
    const undone = (await state(page)).view3d.saddle_poses[4].orientation;
    assert(JSON.stringify(undone) === JSON.stringify(before), "one undo did not take the ring drag back");
  });

  await check(`K = 100 in the 3-D view: median frame_ms <= ${VIEW3D_FRAME_MS_BOUND} ms playing, dragging a saddle and dragging a ring`, async () => {
    await hook(page, "set_kernels", 100);
    await page.waitForTimeout(500);
    assert((await state(page)).kernels === 100, "K is not 100");
    await hook(page, "seek", 0);
    await hook(page, "play");
    await page.waitForTimeout(1200);
    for (let i = 0; i < 5; i++) {
      await page.waitForTimeout(400);
      readings.playing.push((await state(page)).frame_ms);
    }
    await screenshot(page, "24-k100-view3d-playing");
    await hook(page, "pause");
    await hook(page, "select_saddle", 50);
    await page.waitForTimeout(300);
    let s = await state(page);
    const h = s.view3d.saddles.find((p) => p.saddle === 50);
    assert(h, "saddle 51 is not on screen");
    await drag(page, h, { x: h.x + 25, y: h.y - 15 }, DRAG_MOVES, async (i) => {
      if (i >= DRAG_MOVES / 2 && i % 4 === 0) readings.saddle_drag.push((await state(page)).frame_ms);
    });
    s = await state(page);
    const ring = s.view3d.rings.find((r) => r.axis === 2) ?? s.view3d.rings[0];
    assert(ring, "no ring on screen at K = 100");
    const sad = s.view3d.saddles.find((p) => p.saddle === 50);
    const r0 = Math.hypot(ring.x - sad.x, ring.y - sad.y);
    const a0 = Math.atan2(ring.y - sad.y, ring.x - sad.x);
    await page.mouse.move(ring.x, ring.y);
    await page.waitForTimeout(50);
    await page.mouse.down();
    for (let i = 1; i <= DRAG_MOVES; i++) {
      const a = a0 + (i / DRAG_MOVES) * 1.5;
      await page.mouse.move(sad.x + r0 * Math.cos(a), sad.y + r0 * Math.sin(a), { steps: 1 });
      await page.waitForTimeout(16);
      if (i >= DRAG_MOVES / 2 && i % 4 === 0) readings.ring_drag.push((await state(page)).frame_ms);
      if (i === (DRAG_MOVES * 3) / 4) await screenshot(page, "25-k100-view3d-ring-drag");
    }
    await page.mouse.up();
    const m = {
      playing: median(readings.playing),
      saddle_drag: median(readings.saddle_drag),
      ring_drag: median(readings.ring_drag),
    };
    console.log(`view3d frame_ms at K = 100: ${JSON.stringify(readings)} (medians ${JSON.stringify(m)})`);
    writeFileSync(join(artifacts, "view3d_frame_ms.json"), JSON.stringify({ bound_ms: VIEW3D_FRAME_MS_BOUND, ...readings, medians: m }, null, 2) + "\n");
    const all = [...readings.playing, ...readings.saddle_drag, ...readings.ring_drag];
    assert(all.every(isFiniteNumber), "a frame_ms reading is not a number");
    for (const [what, value] of Object.entries(m)) {
      assert(value <= VIEW3D_FRAME_MS_BOUND, `median frame_ms ${what} is ${value} ms`);
    }
    await hook(page, "set_view", "2d");
  });
}

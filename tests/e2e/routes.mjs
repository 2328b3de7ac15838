// Branching SMPs in the browser: a stroke from the path becomes a second route, both routes are
// learned, `decide(route)` steers the rollout onto either, a late decision is refused, the branch's
// end dragged with the mouse moves route 2's goal, and a stroke off the path draws a new path as
// before. Called by e2e.mjs, which counts ROUTE_CHECKS checks.

/** How many checks `routeChecks` runs (e2e.mjs adds them to its CHECKS). */
export const ROUTE_CHECKS = 5;

const distance = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1]);

/** Runs the branch checks on `page` with e2e.mjs's helpers. */
export async function routeChecks({ page, check, assert, state, hook, screenshot }) {
  let branched; // state with the branch
  let stroke; // the branch's stroke, task space
  const decided = async (route) => {
    await hook(page, "seek", 0);
    await hook(page, "decide", route);
    const s = await state(page);
    await hook(page, "seek", s.duration_s);
    return state(page);
  };

  await check("a stroke from the path becomes a branch: two routes learned by one network", async () => {
    await hook(page, "set_topology", "chain");
    await hook(page, "set_kernels", 10);
    await hook(page, "set_param", "duration", 10);
    await hook(page, "load_preset", "circle");
    const before = await state(page);
    assert(before.routes === null, "the circle has no branch");
    const path = before.trajectory;
    const at = Math.floor(path.length / 2);
    const [x, y] = path[at];
    stroke = Array.from({ length: 20 }, (_, i) => [x * (1 + 0.06 * i), y * (1 + 0.06 * i)]);
    await hook(page, "stroke", stroke);
    branched = await state(page);
    const r = branched.routes;
    assert(r && typeof r === "object", "no routes after a stroke from the path");
    assert(JSON.stringify(branched.trajectory) === JSON.stringify(path), "the path changed");
    assert(r.at === at, `the branch starts at point ${r.at}, not ${at}`);
    const k = branched.kernels;
    assert(r.routes[0].length === k && r.routes[0].every((s, i) => s === i), `route 1 is ${r.routes[0]}`);
    assert(r.routes[1][r.saddle + 1] === k, `route 2 does not leave saddle ${r.saddle} for saddle ${k}`);
    assert(r.edges.some(([a, b]) => a === r.saddle && b === k) && r.edges.some(([a, b]) => a === r.saddle && b === r.saddle + 1),
      "the network has no branch at its branch saddle");
    assert(r.saddles === r.edges.length + 1, `${r.saddles} saddles, ${r.edges.length} edges: not a tree`);
    assert(r.taken === 1, `route ${r.taken} shown first`);
    assert(r.branch_s < r.part_s && r.deadline_s >= r.branch_s && r.deadline_s <= branched.duration_s,
      `branch ${r.branch_s} s, part ${r.part_s} s, deadline ${r.deadline_s} s`);
    assert(distance(r.ends[1], stroke[stroke.length - 1]) < 0.1, `route 2 ends at ${r.ends[1]}, its stroke at ${stroke.at(-1)}`);
  });

  await check("decide(2) and decide(1): the rollout follows the chosen route to its end", async () => {
    assert(branched, "needs the branch from the previous check");
    const ends = branched.routes.ends;
    const two = await decided(2);
    assert(two.routes.taken === 2, `decide(2) shows route ${two.routes.taken}`);
    assert(two.routes.route.includes(two.kernels), `route 2 passes ${two.routes.route}`);
    assert(distance(two.position.smp, ends[1]) < 1e-9 && distance(two.position.smp, ends[0]) > 0.3,
      `at the end the SMP is at ${two.position.smp}, route 2 ends at ${ends[1]}`);
    await hook(page, "seek", (two.routes.part_s + two.duration_s) / 2);
    await page.waitForTimeout(300);
    await screenshot(page, "11-route-2-decided");
    const one = await decided(1);
    assert(one.routes.taken === 1 && !one.routes.route.includes(one.kernels), `decide(1) shows route ${one.routes.taken}`);
    assert(distance(one.position.smp, ends[0]) < 1e-9, `at the end the SMP is at ${one.position.smp}, route 1 ends at ${ends[0]}`);
    assert(one.revision === two.revision && two.revision === branched.revision, "a decision is not an edit");
    await hook(page, "seek", (one.routes.part_s + one.duration_s) / 2);
    await page.waitForTimeout(300);
    await screenshot(page, "12-route-1-decided");
  });

  await check("a decision after the deadline is refused and changes nothing", async () => {
    assert(branched, "needs the branch");
    await hook(page, "seek", 0);
    await hook(page, "decide", 1);
    await hook(page, "seek", branched.routes.deadline_s + 0.5);
    const before = await state(page);
    let refused;
    try {
      await hook(page, "decide", 2);
    } catch (error) {
      refused = String(error?.message ?? error);
    }
    assert(refused && refused.includes("too late"), `not refused as too late: ${refused}`);
    const after = await state(page);
    assert(after.routes.taken === 1 && JSON.stringify(after.position) === JSON.stringify(before.position),
      "the route changed after a refused decision");
    let bad;
    try {
      await hook(page, "decide", 3);
    } catch (error) {
      bad = String(error?.message ?? error);
    }
    assert(bad && bad.includes("route 3"), `route 3 was not refused: ${bad}`);
  });

  await check("dragging the branch's end with the mouse moves route 2's end, not route 1's; Ctrl+Z takes it back", async () => {
    const before = await state(page);
    const path = before.trajectory;
    const [x, y] = path[Math.floor(path.length / 2)];
    // A short branch, so that its end is on the canvas, and clear of the handles (a press on a
    // handle grabs the handle first).
    const c = before.canvas_rect;
    let start;
    let e;
    for (const [grow, turn] of [[0.015, 0.01], [0.015, -0.01], [0.02, 0.015], [0.01, -0.015]]) {
      await hook(page, "stroke", Array.from({ length: 20 }, (_, i) =>
        [x * (1 + grow * i) - turn * i * y, y * (1 + grow * i) + turn * i * x]));
      // A pointer move over the canvas draws a frame, which places the branch's end on screen.
      await page.mouse.move(c.x + c.w / 2, c.y + c.h / 2);
      await page.waitForTimeout(300);
      start = await state(page);
      e = start.branch_end_screen;
      if (e && !start.handles.some((h) => Math.hypot(h.x - e.x, h.y - e.y) < 25)) break;
    }
    assert(e, `the branch's end is not on the canvas: ends ${JSON.stringify(start.routes?.ends)}, view ${JSON.stringify(start.canvas_view)}`);
    const [dx, dy] = [40, -30];
    await page.mouse.move(e.x, e.y);
    await page.waitForTimeout(50);
    await page.mouse.down();
    for (let m = 1; m <= 10; m++) {
      await page.mouse.move(e.x + (dx * m) / 10, e.y + (dy * m) / 10, { steps: 1 });
      await page.waitForTimeout(16);
    }
    await page.mouse.up();
    await page.waitForTimeout(300);
    let after = await state(page);
    for (const deadline = Date.now() + 10_000; after.busy && Date.now() < deadline; ) {
      await page.waitForTimeout(50);
      after = await state(page);
    }
    const [r0, r1] = [start.routes.ends, after.routes.ends];
    const moved = distance(r1[1], r0[1]);
    // The pointer moved 50 px; the view is about 1.6 units over ~500 px.
    assert(moved > 0.05, `route 2's end moved ${moved}; revision ${start.revision} -> ${after.revision}, ` +
      `the end at ${JSON.stringify(e)}, goal at ${JSON.stringify(start.goal_screen)}, view ${JSON.stringify(start.canvas_view)} -> ${JSON.stringify(after.canvas_view)}, ` +
      `handles near: ${JSON.stringify(start.handles.filter((h) => Math.hypot(h.x - e.x, h.y - e.y) < 30))}`);
    assert(distance(r1[0], r0[0]) < 0.02, `route 1's end moved ${distance(r1[0], r0[0])}`);
    assert(JSON.stringify(after.trajectory) === JSON.stringify(start.trajectory), "the path changed");
    await screenshot(page, "13-branch-end-dragged");
    await page.keyboard.press("Control+z");
    await page.waitForTimeout(300);
    const undone = await state(page);
    assert(distance(undone.routes.ends[1], r0[1]) < 1e-9, `undo left route 2's end at ${undone.routes.ends[1]}`);
  });

  await check("a stroke off the path draws a new path, as without branches", async () => {
    assert(branched, "needs the branch");
    const off = Array.from({ length: 20 }, (_, i) => [-0.3 + 0.03 * i, 0.1 * Math.sin(i / 3)]);
    await hook(page, "stroke", off);
    const s = await state(page);
    assert(s.routes === null, "a stroke from the circle's inside made a branch");
    assert(JSON.stringify(s.trajectory) !== JSON.stringify(branched.trajectory), "the path did not change");
    await hook(page, "load_preset", "circle");
  });
}

// Branching SMPs in the browser: a stroke from the path becomes a second route, both routes are
// learned, `decide(route)` steers the rollout onto either, a late decision is refused, and a stroke
// off the path draws a new path as before. Called by e2e.mjs, which counts ROUTE_CHECKS checks.

/** How many checks `routeChecks` runs (e2e.mjs adds them to its CHECKS). */
export const ROUTE_CHECKS = 4;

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

// Loads a `symdock view` page in Debian's chromium (headless, through playwright-core) and checks it
// against the files of the directory it was made from:
//   every page: no console errors, page errors or failed requests; no raw JSON (or raw summary.md)
//     visible; a summary panel (#summary) whose numbers (span[data-field]) agree with the files to
//     the digits shown, "—" where the file has no value;
//   plan page: plan.json's status, T, lower bound and gap, flown contact speed against the capture
//     window, impulses, clearances and the resolved-rate comparison; every time plot (svg.timeplot)
//     has numeric tick labels on both axes at a 1-2-5 step, a gridline per tick, "t [s]" under it and
//     a y axis title with a unit; the t ticks lie within trajectory.csv's times; moving the slider
//     moves the structure and play advances the time (waited for as an event, no fixed sleep);
//   campaign page: montecarlo's summary.json rates, Wilson intervals and percentiles, or bench's
//     success rates with their 95 % Wilson intervals recomputed here from results.csv; a click on a
//     run fills #detail with that run's fields.
// Keeps a full-page screenshot. Prints one JSON object (tests/test_view.cpp reads it).
// Usage: node check.js PAGE.html plan|campaign SCREENSHOT.png [DIR]   (DIR: default PAGE's folder)
'use strict';
const fs = require('fs');
const path = require('path');
const { chromium } = require('playwright-core');

const DASH = '\u2014';

/// The shown text of a number as a JS number ("−" is U+2212), NaN if it is none.
function shownNumber(text) { return Number(text.trim().replace(/\u2212/g, '-')); }

/// Compares the summary panel's fields with the expected values: numbers to half a unit of the last
/// digit shown, strings exactly, null as "—".
function compare(shown, expected) {
  const mismatches = [];
  for (const [field, want] of Object.entries(expected)) {
    const got = shown[field];
    if (got === undefined) { mismatches.push(`${field}: not on the page`); continue; }
    if (want === null || want === undefined || (typeof want === 'number' && !isFinite(want))) {
      if (got.trim() !== DASH) mismatches.push(`${field}: shown ${got}, expected ${DASH} (no value)`);
    } else if (typeof want === 'number') {
      const v = shownNumber(got), decimals = (got.trim().split('.')[1] || '').length;
      if (!(Math.abs(v - want) <= 0.5 * Math.pow(10, -decimals) * (1 + 1e-9) + 1e-12)) mismatches.push(`${field}: shown ${got}, expected ${want}`);
    } else if (got.trim() !== String(want)) {
      mismatches.push(`${field}: shown ${got}, expected ${want}`);
    }
  }
  return mismatches;
}

/// Tick labels: at least 3, numbers, equally spaced at 1, 2 or 5 times a power of ten, increasing.
function tickProblems(labels, axis) {
  const v = labels.map(shownNumber), out = [];
  if (v.length < 3) out.push(`${axis}: ${v.length} tick labels`);
  if (v.some((x) => !isFinite(x))) out.push(`${axis}: non-numeric tick label in ${JSON.stringify(labels)}`);
  if (v.length < 2 || out.length) return out;
  const step = v[1] - v[0];
  if (!(step > 0)) return [`${axis}: ticks not increasing ${JSON.stringify(labels)}`];
  for (let i = 2; i < v.length; ++i) {
    if (Math.abs(v[i] - v[i - 1] - step) > 1e-6 * step) out.push(`${axis}: uneven ticks ${JSON.stringify(labels)}`);
  }
  const mantissa = step / Math.pow(10, Math.floor(Math.log10(step) + 1e-9));
  if (![1, 2, 5].some((m) => Math.abs(mantissa - m) < 1e-6)) out.push(`${axis}: step ${step} is not a 1-2-5 step`);
  return out;
}

function wilson(k, n) {  // 95 % Wilson score interval, z = the normal distribution's 0.975 quantile
  const z = 1.959963984540054, p = k / n, z2 = z * z;
  const centre = (p + z2 / (2 * n)) / (1 + z2 / n), half = z / (1 + z2 / n) * Math.sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  return [Math.max(0, centre - half), Math.min(1, centre + half)];
}

const mm = (v) => (typeof v === 'number' ? 1000 * v : null);

function planExpected(dir) {
  const P = JSON.parse(fs.readFileSync(path.join(dir, 'plan.json'), 'utf8'));
  const V = (P.stages || {}).validation || null, R = P.resolved_rate || null, C = P.contact || {};
  const w = C.window || [null, null];
  const vn = V ? V.normal_speed : null;
  const gap = typeof P.lower_bound === 'number' ? 100 * (P.duration - P.lower_bound) / P.lower_bound : null;
  return {
    status: P.status, duration: P.duration, lower_bound: P.lower_bound, gap,
    contact_speed: mm(vn), window_min: mm(w[0]), window_max: mm(w[1]),
    window_verdict: vn === null ? `${DASH} no flown contact` : (vn >= w[0] && vn <= w[1] ? 'inside' : 'outside'),
    plan_status: P.status, plan_time: P.duration, plan_v_n: mm(C.normal_speed), plan_impulse: C.impulse, plan_clearance: mm(P.min_clearance),
    flown_status: V ? V.status : null, flown_time: V ? V.time : null, flown_v_n: mm(vn), flown_impulse: V ? V.impulse : null,
    flown_clearance: V ? mm(V.min_clearance) : null, flown_final_error: V ? mm(V.final_error) : null,
    rr_status: R ? R.status : null, rr_time: R ? R.time : null, rr_clearance: R ? mm(R.min_clearance) : null,
    rr_excursion: R ? R.joint_limit_excursion_deg : null, rr_final_error: R ? mm(R.final_error) : null,
  };
}

function montecarloExpected(dir) {
  const S = JSON.parse(fs.readFileSync(path.join(dir, 'summary.json'), 'utf8'));
  const N = S.nominal_plan || {};
  const e = { status: S.status, nominal_duration: N.duration, nominal_v_n: mm(N.normal_speed), nominal_impulse: N.impulse,
              window_min: mm(N.window[0]), window_max: mm(N.window[1]) };
  const scale = { time: 1, normal_speed: 1000, impulse: 1, min_clearance: 1000, final_error: 1000, frame_rotation_deg: 1 };
  for (const [m, r] of Object.entries(S.methods)) {
    e[`${m}.captured`] = r.captured; e[`${m}.docked`] = r.docked;
    for (const key of ['capture', 'docked']) {
      e[`${m}.${key}_rate`] = 100 * r[`${key}_rate`];
      e[`${m}.${key}_low`] = 100 * r[`${key}_rate_wilson95`][0];
      e[`${m}.${key}_high`] = 100 * r[`${key}_rate_wilson95`][1];
    }
    for (const [k, s] of Object.entries(scale)) {
      for (const p of ['p5', 'p50', 'p95']) { const v = (r[k] || {})[p]; e[`${m}.${k}.${p}`] = typeof v === "number" ? s * v : null; }
    }
  }
  return e;
}

function benchExpected(dir) {
  const lines = fs.readFileSync(path.join(dir, 'results.csv'), 'utf8').split('\n').filter((l) => l);
  const head = lines[0].split(','), cm = head.indexOf('method'), cd = head.indexOf('docked');
  const count = {};
  for (const l of lines.slice(1)) {
    const c = l.split(','), x = count[c[cm]] || (count[c[cm]] = { n: 0, k: 0 });
    x.n += 1; x.k += c[cd] === '1' ? 1 : 0;
  }
  const e = {};
  let best = 0;
  for (const [m, { n, k }] of Object.entries(count)) {
    const [lo, hi] = wilson(k, n);
    e[`${m}.success_rate`] = 100 * k / n; e[`${m}.wilson_low`] = 100 * lo; e[`${m}.wilson_high`] = 100 * hi;
    best = Math.max(best, 100 * k / n);
  }
  e.best_rate = best;
  const only = /## Problems where only the planner docks \((\d+)\)/.exec(fs.readFileSync(path.join(dir, 'summary.md'), 'utf8'));
  e.only_planner = only ? +only[1] : null;
  e.status = 'completed';
  return e;
}

async function main() {
  const [page_file, kind, shot, dir_arg] = process.argv.slice(2);
  const dir = dir_arg || path.dirname(page_file);
  const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox', '--disable-gpu'] });
  const errors = [];
  try {
    const page = await browser.newPage({ viewport: { width: 1000, height: 1300 } });
    page.on('console', (m) => { if (m.type() === 'error') errors.push('console: ' + m.text()); });
    page.on('pageerror', (e) => errors.push('pageerror: ' + e.message));
    page.on('requestfailed', (r) => errors.push('request failed: ' + r.url()));
    await page.goto('file://' + page_file, { waitUntil: 'load' });
    const result = { kind };

    // the summary panel
    const panel = await page.$('#summary');
    result.summary_visible = panel !== null && (await panel.isVisible());
    const shown = await page.$$eval('#summary [data-field]', (els) => Object.fromEntries(els.map((e) => [e.dataset.field, e.textContent])));
    result.summary_fields = Object.keys(shown).length;
    const text = await page.evaluate(() => document.body.innerText);
    result.raw_json_visible = /"[A-Za-z_]+"\s*:/.test(text) || /[{[]\s*\n\s*"/.test(text);
    result.raw_markdown_visible = /\|\s*---|^#+ /m.test(text);

    if (kind === 'plan') {
      result.summary_mismatches = compare(shown, planExpected(dir));
      const times = fs.readFileSync(path.join(dir, 'trajectory.csv'), 'utf8').split('\n').filter((l) => l).slice(1).map((l) => Number(l.split(',')[0]));
      const t_end = times[times.length - 1];
      const plots = await page.$$eval('svg.timeplot', (svgs) => svgs.map((s) => ({
        id: s.id,
        x_ticks: [...s.querySelectorAll('text.tick-x')].map((t) => t.textContent),
        y_ticks: [...s.querySelectorAll('text.tick-y')].map((t) => t.textContent),
        x_title: (s.querySelector('text.axis-title-x') || {}).textContent || '',
        y_title: (s.querySelector('text.axis-title-y') || {}).textContent || '',
        grid: s.querySelectorAll('g.grid line').length })));
      result.plots = plots.map((p) => {
        const problems = [...tickProblems(p.x_ticks, 'x'), ...tickProblems(p.y_ticks, 'y')];
        const xs = p.x_ticks.map(shownNumber);
        if (xs.length && (xs[0] < 0 || xs[xs.length - 1] > t_end + 1e-9)) problems.push(`x ticks ${xs[0]}..${xs[xs.length - 1]} outside [0, ${t_end}] s`);
        if (p.x_title !== 't [s]') problems.push(`x axis title "${p.x_title}"`);
        if (!/^\S.*\[[^\]]+\]$/.test(p.y_title)) problems.push(`y axis title without a unit: "${p.y_title}"`);
        if (p.grid < p.x_ticks.length + p.y_ticks.length) problems.push(`${p.grid} gridlines for ${p.x_ticks.length + p.y_ticks.length} ticks`);
        return { id: p.id, x_ticks: p.x_ticks.length, y_ticks: p.y_ticks.length, y_title: p.y_title, problems };
      });

      const before = await page.getAttribute('#structure', 'points');
      const max = +(await page.getAttribute('#slider', 'max'));
      await page.$eval('#slider', (s, v) => { s.value = v; s.dispatchEvent(new Event('input')); }, Math.floor(max / 2));
      const middle = await page.getAttribute('#structure', 'points');
      const time_middle = await page.textContent('#time');
      await page.click('#play');
      await page.waitForFunction((t) => document.getElementById('time').textContent !== t, time_middle);
      await page.click('#play');
      const time_played = await page.textContent('#time');
      // back to the middle for the screenshot (the play above may have advanced any number of frames)
      await page.$eval('#slider', (s, v) => { s.value = v; s.dispatchEvent(new Event('input')); }, Math.floor(max / 2));
      Object.assign(result, {
        frames: max + 1, structure_moved: before !== middle && middle.length > 0, points: middle.split(' ').length,
        time_middle, play_advanced: time_played !== time_middle });
    } else {
      const bench = fs.existsSync(path.join(dir, 'results.csv'));
      result.campaign = bench ? 'bench' : 'montecarlo';
      result.summary_mismatches = compare(shown, bench ? benchExpected(dir) : montecarloExpected(dir));
      const rows = await page.$$eval('#runs tr.run', (r) => r.length);
      const before = await page.textContent('#detail');
      await page.click('#runs tr.run:nth-child(3)');
      const after = await page.textContent('#detail');
      Object.assign(result, { rows, detail_changed: before !== after, detail_lines: after.split('\n').length,
                              charts: await page.$$eval('div.chart svg', (s) => s.length) });
    }
    await page.screenshot({ path: shot, fullPage: true });
    result.errors = errors;
    console.log(JSON.stringify(result));
  } finally {
    await browser.close();
  }
}

main().catch((e) => { console.error(e); process.exit(1); });

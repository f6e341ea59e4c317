// The page of `symdock view` (docs/commands.md "symdock view"): HTML, style and script in one
// template; viewPage() (handoff/view_page.cpp) puts the data (one JSON object, "</" escaped) where
// @DATA@ is. Nothing is loaded from elsewhere.
//
// Layout. Plan pages: the summary panel (#summary: status, T against the certified lower bound, the
// flown contact speed against the capture window, impulse, and a table of the plan, its flight on
// the true chain and the resolved-rate comparison), the scene (#scene) with its legend and the time
// slider, then one time plot per quantity (svg.timeplot: joint angles, joint rates, end A speed)
// with 1-2-5 ticks, light gridlines, axis titles with units, a cursor at the slider's time (a click
// or drag on a plot moves it) and a legend that reads the values at the cursor.
// Campaign pages: the summary panel (bench: summary.md's per-method table with the Wilson interval
// of each success rate; montecarlo: summary.json's rates and percentiles), summary.md's other
// sections as tables, the campaign's SVG charts, and the runs table (#runs, click one: #detail).
// Numbers the tests compare carry data-field attributes; a missing value shows an em dash and the
// reason.
#include "handoff/view_page.hpp"

namespace symdock {

std::string_view viewPageTemplate() {
  return R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>symdock view</title>
<style>
:root{--ink:#1d232a;--muted:#68727d;--line:#d8dde3;--soft:#f6f8fa;--ok:#1c7530;--okbg:#e3f3e6;--bad:#b3261e;--badbg:#fbe8e6}
body{font:13px/1.45 "DejaVu Sans",system-ui,sans-serif;margin:16px 20px;color:var(--ink);max-width:960px}
h1{font-size:17px;margin:0}
.sub{color:var(--muted);font-size:12px;margin:2px 0 12px;word-break:break-all}
h2{font-size:12px;text-transform:uppercase;letter-spacing:.05em;color:var(--muted);margin:0 0 8px;font-weight:600}
h3{font-size:13px;margin:14px 0 6px}
.panel{border:1px solid var(--line);border-radius:6px;padding:12px 14px;margin:0 0 14px;background:#fff}
.cards{display:grid;grid-template-columns:repeat(3,1fr);gap:10px;margin-bottom:12px}
.card{border:1px solid var(--line);border-radius:4px;padding:8px 10px;background:var(--soft)}
.card .k{font-size:11px;color:var(--muted);text-transform:uppercase;letter-spacing:.05em;margin-bottom:2px}
.card .big{font-size:19px;font-weight:600}
.card .line{margin-top:2px}
.card .note{color:var(--muted);font-size:11px;margin-top:3px}
.num{font-variant-numeric:tabular-nums}
.unit{color:var(--muted)}
.missing{color:var(--muted)}
.reason{color:var(--muted);font-size:11px;font-style:italic;font-weight:400}
.na{color:#aab1b8}
.badge{display:inline-block;padding:0 8px;border-radius:10px;font-weight:600;font-size:12px;line-height:19px;vertical-align:1px}
.badge.ok{color:var(--ok);background:var(--okbg)} .badge.bad{color:var(--bad);background:var(--badbg)} .badge.neutral{color:var(--muted);background:#eceff2}
.flag{font-size:11px;margin-left:6px} .flag.bad{color:var(--bad)} .flag.ok{color:var(--ok)}
table.t{border-collapse:collapse;width:100%;font-size:12.5px}
.t th,.t td{padding:4px 8px;border-bottom:1px solid #e9ecef;text-align:right;white-space:nowrap}
.t th:first-child,.t td:first-child{text-align:left}
.t thead th{font-weight:600;color:var(--muted);font-size:11.5px;border-bottom:1px solid var(--line);vertical-align:bottom;white-space:normal}
.t th.grp{text-align:center;border-bottom:1px solid #e9ecef}
.t td.txt,.t th.txt{text-align:left}
.t td.bad{color:var(--bad)} .t td.wrap{white-space:normal}
.t tbody tr:last-child td{border-bottom:0}
.scroll{overflow-x:auto}
svg.plot{display:block;border:1px solid var(--line);border-radius:4px;background:#fff}
svg.timeplot{display:block;margin:8px 0 0;border:1px solid var(--line);border-radius:4px;background:#fff;cursor:crosshair;user-select:none}
svg.timeplot text{font-family:"DejaVu Sans",system-ui,sans-serif}
.legend{display:flex;flex-wrap:wrap;gap:4px 14px;font-size:12px;margin:6px 0 2px;color:var(--ink)}
.legend span{display:inline-flex;align-items:center;gap:5px}
.controls{display:flex;gap:12px;align-items:center;margin:8px 0 4px}
.controls input{flex:1}
.controls button{font:inherit;min-width:64px;padding:2px 10px}
#time{font-variant-numeric:tabular-nums;min-width:150px;text-align:right}
.chart{margin:8px 0}
.md p,p.foot{margin:6px 0 0;color:var(--muted);font-size:11.5px}
.chart svg{display:block;width:100%;height:auto}
.md ul{margin:4px 0 8px;padding-left:20px}
#runs{border-collapse:collapse;font-size:12px} #runs td,#runs th{border:1px solid #e3e6ea;padding:2px 6px;font-variant-numeric:tabular-nums}
#runs th{background:var(--soft);font-weight:600}
tr.run{cursor:pointer} tr.run:hover{background:#eef3fb} tr.sel{background:#dce7fb}
#detail{background:var(--soft);border:1px solid var(--line);border-radius:4px;padding:8px;font-size:12px;min-height:40px;max-height:320px;overflow:auto}
</style></head><body>
<h1 id="title"></h1>
<div class="sub" id="source"></div>
<div id="app"></div>
<script id="data" type="application/json">@DATA@</script>
<script>
(function(){
'use strict';
const D = JSON.parse(document.getElementById('data').textContent);
document.getElementById('title').textContent = D.title;
document.getElementById('source').textContent = D.source || '';
document.title = D.title;
const app = document.getElementById('app');
const NS = 'http://www.w3.org/2000/svg';
const DASH = '\u2014', MINUS = '\u2212';
function el(tag, attrs, parent){ const e = document.createElementNS(NS, tag); for (const k in attrs) e.setAttribute(k, attrs[k]); if (parent) parent.appendChild(e); return e; }
function html(tag, attrs, parent, text){ const e = document.createElement(tag); for (const k in attrs) e.setAttribute(k, attrs[k]); if (text !== undefined) e.textContent = text; if (parent) parent.appendChild(e); return e; }
function pts(a){ return a.map(p => p[0].toFixed(5) + ',' + (-p[1]).toFixed(5)).join(' '); }
function get(o, path){ return path.split('.').reduce((a, k) => (a === null || a === undefined) ? undefined : a[k], o); }
function isNum(v){ return typeof v === 'number' && isFinite(v); }

// ---- numbers as shown: d decimals, U+2212 for negatives; sig: about n significant digits
function fix(v, d){ const s = Math.abs(v).toFixed(d); return (v < 0 && +s !== 0 ? MINUS : '') + s; }
function sigDecimals(v, n){ return isNum(v) && v !== 0 ? Math.min(8, Math.max(0, n - 1 - Math.floor(Math.log10(Math.abs(v))))) : n - 1; }
// A number with its unit (span.num carries data-field), or an em dash and the reason it is missing
// (quiet: the reason as the dash's tooltip only, where the same reason is shown once nearby).
function value(parent, field, v, d, unit, reason, quiet){
  const s = html('span', {class:'val'}, parent);
  if (!isNum(v)) {
    html('span', {class:'num missing', 'data-field':field, title:reason || 'not reported'}, s, DASH);
    if (!quiet) html('span', {class:'reason'}, s, ' ' + (reason || 'not reported'));
    return s;
  }
  html('span', {class:'num', 'data-field':field}, s, fix(v, d === 'sig' ? sigDecimals(v, 4) : d));
  if (unit) html('span', {class:'unit'}, s, '\u2009' + unit);
  return s;
}
function badge(parent, field, text, kind){ return html('span', {class:'badge ' + kind, 'data-field':field}, parent, text); }
function card(parent, key){ const c = html('div', {class:'card'}, parent); html('div', {class:'k'}, c, key); return c; }
function table(parent, head){
  const t = html('table', {class:'t'}, parent), tr = html('tr', {}, html('thead', {}, t));
  head.forEach(h => html('th', {}, tr, h));
  return html('tbody', {}, t);
}
function na(td){ html('span', {class:'na'}, td, 'n/a'); }
const GOOD = new Set(['planned', 'captured', 'completed', 'certified', 'converged', 'solved']);

// ---- axes: 1-2-5 steps
function niceStep(span, n){
  const raw = span / n, p = Math.pow(10, Math.floor(Math.log10(raw))), f = raw / p;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * p;
}
function stepDecimals(step){ return Math.max(0, Math.ceil(-Math.log10(step) - 1e-9)); }
function ticksOf(lo, hi, step){ const t = []; for (let k = Math.ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; ++k) t.push(k * step); return t; }

// ================================================================ plan page
function planSummary(){
  const P = D.plan, V = get(P, 'stages.validation'), R = P.resolved_rate, RL = P.resolved_rate_limited, C = P.contact || {};
  const failed = P.status !== 'planned';
  const why = {no_path:'the sampling stage found no path', nlp_failed:'the optimisation did not converge',
               validation_failed:'the flight on the true chain did not dock', infeasible_target:'the target cannot be reached'};
  const stageReason = stage => 'no ' + stage + ' (' + (why[P.status] || P.status) + ')';
  const panel = html('section', {id:'summary', class:'panel'}, app);
  html('h2', {}, panel, 'Summary');
  const cards = html('div', {class:'cards'}, panel);

  let c = card(cards, 'Status');
  const b = html('div', {class:'big'}, c); badge(b, 'status', P.status, failed ? 'bad' : 'ok');
  html('div', {class:'line'}, c, P.message || (failed ? why[P.status] || '' : ''));
  html('div', {class:'note'}, c, 'objective ' + (P.objective || '?') + ' \u00b7 drive ' + (P.drive || '?'));

  c = card(cards, 'Duration T vs certified lower bound');
  value(html('div', {class:'big'}, c), 'duration', P.duration, 3, 's', stageReason('plan'));
  const bstat = get(P, 'stages.bound.status');
  const boundReason = P.objective === 'impact' ? 'impact objective: no time bound' : bstat ? 'bound stage: ' + bstat.replace(/_/g, ' ') : 'bound not computed';
  let l = html('div', {class:'line'}, c, 'bound ');
  value(l, 'lower_bound', P.lower_bound, 3, 's', boundReason);
  if (isNum(P.lower_bound) && bstat) html('span', {class:'flag ' + (bstat === 'certified' ? 'ok' : '')}, l, bstat.replace(/_/g, ' '));
  l = html('div', {class:'line'}, c, 'gap ');
  const gap = isNum(P.duration) && isNum(P.lower_bound) && P.lower_bound > 0 ? 100 * (P.duration - P.lower_bound) / P.lower_bound : null;
  value(l, 'gap', gap, 1, '%', isNum(P.lower_bound) ? 'no plan' : 'no bound');
  if (gap !== null) html('span', {class:'note'}, l, '  (T \u2212 bound) / bound');

  c = card(cards, 'Contact speed vs capture window');
  const w = Array.isArray(C.window) ? C.window.map(x => 1000 * x) : [null, null];
  const vn = V ? 1000 * V.normal_speed : null;
  l = html('div', {class:'big'}, c);
  html('span', {class:'unit', style:'font-size:13px;font-weight:400'}, l, 'v_n ');
  value(l, 'contact_speed', vn, 2, 'mm/s', V ? 'not reported' : 'no flight on the true chain');
  l = html('div', {class:'line'}, c, 'window [');
  value(l, 'window_min', w[0], 2, ''); l.append(', '); value(l, 'window_max', w[1], 2, 'mm/s'); l.append('] ');
  const inside = isNum(vn) && isNum(w[0]) && isNum(w[1]) ? vn >= w[0] && vn <= w[1] : null;
  if (inside === null) html('span', {class:'reason', 'data-field':'window_verdict'}, l, DASH + ' no flown contact');
  else badge(l, 'window_verdict', inside ? 'inside' : 'outside', inside ? 'ok' : 'bad');
  windowGauge(c, w, vn, isNum(C.normal_speed) ? 1000 * C.normal_speed : null, inside);

  if (P.robust) {
    const Rb = P.robust;
    c = card(cards, 'Robust plan: docked rate proven under the dispersions');
    const rb = html('div', {class:'big'}, c); badge(rb, 'robust_status', Rb.certified ? 'certified' : 'not certified', Rb.certified ? 'ok' : 'bad');
    l = html('div', {class:'line'}, c, 'docked ' + Rb.docked_runs + ' of ' + Rb.runs + ' runs, Wilson lower end ');
    value(l, 'robust_wilson_low', Rb.wilson_low, 5, '');
    html('div', {class:'line'}, c, 'required ' + Rb.docked + ' at ' + (100 * Rb.confidence) + ' % confidence, seed ' + Rb.seed);
    l = html('div', {class:'line'}, c, 'T ');
    value(l, 'robust_duration', Rb.duration, 4, 's'); l.append(' against the nominal '); value(l, 'robust_nominal', Rb.nominal_duration, 4, 's');
    l.append(' (+'); value(l, 'robust_cost', Rb.cost_percent, 2, '%'); l.append(')');
  }

  html('h3', {}, panel, 'Plan, its flight on the true chain, and resolved-rate control');
  const body = table(panel, ['', 'plan (symmetric model)', 'flown (true chain, tracker)', 'resolved-rate (Eq. 43, true chain)',
                              'resolved-rate within max_accel']);
  const vReason = V ? 'not reported (flight ' + V.status + ')' : stageReason('flight');
  const rReason = R ? 'not reported (' + R.status + ')' : 'not flown' + (P.status === 'infeasible_target' ? ' (infeasible target)' : '');
  const lReason = RL ? 'not reported (' + RL.status + ')' : 'not flown';
  function row(label, cells){
    const tr = html('tr', {}, body); html('td', {}, tr, label);
    cells.forEach(x => {
      const td = html('td', {}, tr);
      if (x === null) na(td);
      else if (x.status !== undefined) { if (x.status) badge(td, x.field, x.status, GOOD.has(x.status) ? 'ok' : 'bad'); else value(td, x.field, null, 0, '', x.reason); }
      else { value(td, x.field, x.v, x.d, '', x.reason, true); if (x.bad) td.classList.add('bad'); if (x.note && isNum(x.v)) html('div', {class:'reason'}, td, x.note); }
    });
  }
  const has = (o, k) => o ? o[k] : null;
  const mm = v => isNum(v) ? 1000 * v : v;
  row('status', [{field:'plan_status', status:P.status}, {field:'flown_status', status:has(V, 'status'), reason:vReason},
                 {field:'rr_status', status:has(R, 'status'), reason:rReason}, {field:'rl_status', status:has(RL, 'status'), reason:lReason}]);
  row('time [s]', [{field:'plan_time', v:P.duration, d:3, reason:stageReason('plan')}, {field:'flown_time', v:has(V, 'time'), d:3, reason:vReason},
                   {field:'rr_time', v:has(R, 'time'), d:3, reason:rReason}, {field:'rl_time', v:has(RL, 'time'), d:3, reason:lReason}]);
  row('contact v_n [mm/s]', [{field:'plan_v_n', v:mm(C.normal_speed), d:2, reason:stageReason('plan')}, {field:'flown_v_n', v:mm(has(V, 'normal_speed')), d:2, reason:vReason}, null, null]);
  row('impulse [N s]', [{field:'plan_impulse', v:C.impulse, d:'sig', reason:stageReason('plan')}, {field:'flown_impulse', v:has(V, 'impulse'), d:'sig', reason:vReason}, null, null]);
  const rc = mm(has(R, 'min_clearance')), fu = has(R, 'first_unsafe_time');
  const fc = mm(has(V, 'min_clearance'));
  row('min clearance [mm]', [{field:'plan_clearance', v:mm(P.min_clearance), d:2, reason:stageReason('plan')},
                             {field:'flown_clearance', v:fc, d:2, reason:vReason, bad:isNum(fc) && fc < 0, note:'certified bound'},
                             {field:'rr_clearance', v:rc, d:2, reason:rReason, bad:isNum(rc) && rc < 0,
                              note:isNum(rc) && rc < 0 ? 'collision' + (isNum(fu) ? ' from t = ' + fix(fu, 2) + ' s' : '') : 'certified bound'},
                             {field:'rl_clearance', v:mm(has(RL, 'min_clearance')), d:2, reason:lReason,
                              bad:isNum(has(RL, 'min_clearance')) && has(RL, 'min_clearance') < 0, note:'certified bound'}]);
  const ex = has(R, 'joint_limit_excursion_deg');
  row('joint-limit excursion [deg]', [null, null, {field:'rr_excursion', v:ex, d:1, reason:rReason, bad:isNum(ex) && ex > 0,
                                                   note:isNum(ex) ? (ex > 0 ? 'beyond the joint limits' : 'within the joint limits') : undefined},
                                      {field:'rl_excursion', v:has(RL, 'joint_limit_excursion_deg'), d:1, reason:lReason}]);
  const pr = has(R, 'peak_rate_change'), pl = has(RL, 'peak_rate_change');
  row('peak rate change / dT [rad/s\u00b2]', [null, null,
      {field:'rr_rate_change', v:pr, d:3, reason:rReason, bad:R && !R.within_accel_limit, note:R ? (R.within_accel_limit ? 'within max_accel' : 'beyond max_accel: a limit the plan honours') : undefined},
      {field:'rl_rate_change', v:pl, d:3, reason:lReason, note:RL ? 'within max_accel' : undefined}]);
  row('final error [mm]', [null, {field:'flown_final_error', v:mm(has(V, 'final_error')), d:2, reason:vReason},
                           {field:'rr_final_error', v:mm(has(R, 'final_error')), d:2, reason:rReason},
                           {field:'rl_final_error', v:mm(has(RL, 'final_error')), d:2, reason:lReason}]);
}

// The capture window [v_min, v_max] as a band, the flown v_n (bar) and the planned v_n (open triangle).
function windowGauge(parent, w, flown, planned, inside){
  if (!isNum(w[0]) || !isNum(w[1])) return;
  const W = 280, H = 38, L = 10, R = 14;
  const top = Math.max(w[1], isNum(flown) ? flown : 0, isNum(planned) ? planned : 0) * 1.1 || 1;
  const lo = Math.min(0, w[0], isNum(flown) ? flown : 0);
  const X = v => L + (W - L - R) * (v - lo) / (top - lo);
  const svg = el('svg', {id:'window-gauge', width:W, height:H, style:'display:block;margin-top:6px'}, parent);
  el('line', {x1:L, x2:W - R, y1:17, y2:17, stroke:'#c9ced4', 'stroke-width':1}, svg);
  el('rect', {x:X(w[0]), y:11, width:Math.max(1, X(w[1]) - X(w[0])), height:12, fill:'#d5ecda', stroke:'#7bbf8a', 'stroke-width':1}, svg);
  [w[0], w[1]].forEach(v => el('text', {x:X(v), y:35, 'font-size':10, fill:'#68727d', 'text-anchor':'middle'}, svg).textContent = fix(v, stepDecimals(Math.max(1e-3, Math.abs(w[1] - w[0]) / 10))));
  if (isNum(planned)) el('path', {d:'M' + (X(planned) - 4.5) + ',1h9l-4.5,8z', fill:'#fff', stroke:'#444', 'stroke-width':1.2}, svg);
  if (isNum(flown)) el('rect', {x:X(flown) - 1.5, y:8, width:3, height:18, fill:inside ? '#1c7530' : '#b3261e'}, svg);
  const note = html('div', {class:'note'}, parent);
  note.textContent = '\u258c flown v_n   \u25bd planned v_n   band: window [mm/s]';
}

function planView(){
  planSummary();
  const F = D.frames, T = F[F.length-1].t;
  let lo = [1e9,1e9], hi = [-1e9,-1e9];
  const grow = p => { lo[0]=Math.min(lo[0],p[0]); lo[1]=Math.min(lo[1],p[1]); hi[0]=Math.max(hi[0],p[0]); hi[1]=Math.max(hi[1],p[1]); };
  F.forEach(f => f.points.forEach(grow)); D.boundary.forEach(grow); grow(D.target); D.resolved_rate.forEach(grow);
  D.obstacles.forEach(o => { if (o.circle) { grow([o.circle[0]-o.circle[2], o.circle[1]-o.circle[2]]); grow([o.circle[0]+o.circle[2], o.circle[1]+o.circle[2]]); } else o.polygon.forEach(grow); });
  const m = 0.05 * Math.max(hi[0]-lo[0], hi[1]-lo[1]);
  const vb = [lo[0]-m, -hi[1]-m, hi[0]-lo[0]+2*m, hi[1]-lo[1]+2*m];
  const SW = 960, SH = Math.round(Math.min(560, Math.max(300, SW * vb[3] / vb[2])));
  html('h2', {style:'margin-top:4px'}, app, 'Manoeuvre');
  const svg = el('svg', {id:'scene', class:'plot', width:SW, height:SH, viewBox:vb.join(' ')}, app);
  const w = Math.max(vb[2] / SW, vb[3] / SH);  // metres per pixel
  el('polygon', {points:pts(D.boundary), fill:'none', stroke:'#2a8a3e', 'stroke-width':1.2*w, 'stroke-dasharray':(6*w)+','+(4*w)}, svg);
  D.obstacles.forEach(o => { if (o.circle) el('circle', {cx:o.circle[0], cy:-o.circle[1], r:o.circle[2], fill:'#c0392b', 'fill-opacity':0.3, stroke:'#7f1d1d', 'stroke-width':w}, svg);
                             else el('polygon', {points:pts(o.polygon), fill:'#c0392b', 'fill-opacity':0.3, stroke:'#7f1d1d', 'stroke-width':w}, svg); });
  el('polyline', {points:pts(D.resolved_rate), fill:'none', stroke:'#8e44ad', 'stroke-width':1.2*w, 'stroke-dasharray':(5*w)+','+(3*w)}, svg);
  if (D.validated.length) el('polyline', {points:pts(D.validated), fill:'none', stroke:'#1f5fa8', 'stroke-width':1.4*w, 'stroke-dasharray':(2*w)+','+(2*w)}, svg);
  el('polyline', {points:pts(D.planned), fill:'none', stroke:'#e67e22', 'stroke-width':2*w, 'stroke-opacity':0.85}, svg);
  const target = el('path', {d:'', fill:'none', stroke:'#8e44ad', 'stroke-width':2*w}, svg);
  el('line', {x1:-6*w, y1:0, x2:6*w, y2:0, stroke:'#555', 'stroke-width':w}, svg); el('line', {x1:0, y1:-6*w, x2:0, y2:6*w, stroke:'#555', 'stroke-width':w}, svg);
  const structure = el('polyline', {id:'structure', points:'', fill:'none', stroke:'#2b2f33', 'stroke-width':3*w, 'stroke-linejoin':'round', 'stroke-linecap':'round'}, svg);
  const endA = el('circle', {id:'end-a', r:4*w, fill:'#e67e22', stroke:'#fff', 'stroke-width':w}, svg);
  // scale bar, bottom left
  const bar = niceStep(vb[2], 6), bx = vb[0] + 14*w, by = vb[1] + vb[3] - 14*w;
  el('path', {d:'M'+bx+','+(by-4*w)+'v'+(4*w)+'h'+bar+'v'+(-4*w), fill:'none', stroke:'#444', 'stroke-width':1.2*w}, svg);
  el('text', {x:bx + bar/2, y:by - 7*w, 'font-size':11*w, 'text-anchor':'middle', fill:'#444'}, svg).textContent = (bar >= 1 ? fix(bar, stepDecimals(bar)) + ' m' : fix(1000*bar, stepDecimals(1000*bar)) + ' mm');
  el('text', {x:6*w, y:-6*w, 'font-size':10*w, fill:'#777'}, svg).textContent = 'CoM';
  const leg = html('div', {class:'legend'}, app);
  function swatch(colour, dash, width, text){
    const s = html('span', {}, leg), g = el('svg', {width:26, height:10}, s);
    el('line', {x1:1, x2:25, y1:5, y2:5, stroke:colour, 'stroke-width':width, 'stroke-dasharray':dash}, g);
    html('span', {}, s, text);
  }
  swatch('#e67e22', '', 2.5, 'planned end A');
  swatch('#1f5fa8', '2,2', 2, 'validated end A (true chain)');
  swatch('#8e44ad', '5,3', 1.5, 'resolved-rate end A (Eq. 43)');
  swatch('#2a8a3e', '6,4', 1.5, 'symmetric workspace');
  const os = html('span', {}, leg), og = el('svg', {width:14, height:12}, os);
  el('circle', {cx:7, cy:6, r:5, fill:'#c0392b', 'fill-opacity':0.3, stroke:'#7f1d1d'}, og); html('span', {}, os, 'obstacle');
  const ts = html('span', {}, leg), tg = el('svg', {width:14, height:12}, ts);
  el('path', {d:'M2,6L7,1L12,6L7,11Z', fill:'none', stroke:'#8e44ad', 'stroke-width':1.5}, tg); html('span', {}, ts, 'target');

  const ctl = html('div', {class:'controls'}, app);
  const play = html('button', {id:'play'}, ctl, 'play');
  const slider = html('input', {id:'slider', type:'range', min:0, max:F.length-1, value:0, step:1}, ctl);
  const label = html('span', {id:'time'}, ctl, '');

  html('h2', {style:'margin-top:14px'}, app, 'Time histories');
  const palette = ['#1f5fa8','#e67e22','#2a8a3e','#8e44ad','#c0392b','#16a085','#7f8c8d'];
  const joints = k => Array.from({length:D.joints}, (_, j) => ({name:'q_' + (j + 1), colour:palette[j % palette.length], v:F.map(f => f[k][j])}));
  const plots = [
    timePlot({id:'plot-joints', title:'Joint angles', label:'q', unit:'deg', series:joints('q_deg')}),
    timePlot({id:'plot-rates', title:'Joint rates', label:'q\u0307', unit:'deg/s', series:joints('qdot_deg'),
              limits:isNum(D.max_rate_deg) ? [D.max_rate_deg, -D.max_rate_deg] : [],
              note:isNum(D.max_rate_deg) ? 'dashed: \u00b1max rate ' + fix(D.max_rate_deg, 1) + ' deg/s' : ''}),
    timePlot({id:'plot-speed', title:'End A speed', label:'speed', unit:'mm/s', series:[{name:'|v_A|', colour:'#e67e22', v:F.map(f => 1000 * f.speed)}]})];

  function timePlot(o){
    const W = 960, H = 200, L = 66, R = 16, TOP = 30, B = 42, pw = W - L - R, ph = H - TOP - B;
    const svg = el('svg', {id:o.id, class:'timeplot', width:W, height:H}, app);
    let vmin = Infinity, vmax = -Infinity;
    o.series.forEach(s => s.v.forEach(x => { if (isNum(x)) { vmin = Math.min(vmin, x); vmax = Math.max(vmax, x); } }));
    (o.limits || []).forEach(l => { vmin = Math.min(vmin, l); vmax = Math.max(vmax, l); });
    if (!isFinite(vmin)) { vmin = 0; vmax = 1; }
    if (vmax - vmin < 1e-9 * Math.max(1, Math.abs(vmax))) { const h = Math.max(1e-3, 0.1 * Math.abs(vmax)); vmin -= h; vmax += h; }
    const ys = niceStep(vmax - vmin, 4), y0 = Math.floor(vmin / ys + 1e-9) * ys, y1 = Math.ceil(vmax / ys - 1e-9) * ys;
    const xs = niceStep(T, 10);
    const X = t => L + pw * t / T, Y = v => TOP + ph * (y1 - v) / (y1 - y0);
    const grid = el('g', {class:'grid'}, svg), axes = el('g', {class:'axes'}, svg);
    const xd = stepDecimals(xs), yd = stepDecimals(ys);
    ticksOf(0, T, xs).forEach(t => {
      const x = Math.round(X(t)) + 0.5;
      el('line', {x1:x, x2:x, y1:TOP, y2:TOP + ph, stroke:'#ebedf0', 'stroke-width':1}, grid);
      el('line', {x1:x, x2:x, y1:TOP + ph, y2:TOP + ph + 4, stroke:'#9aa1a8', 'stroke-width':1}, axes);
      el('text', {class:'tick-x', x:x, y:TOP + ph + 16, 'font-size':11, fill:'#4a525a', 'text-anchor':'middle'}, axes).textContent = fix(t, xd);
    });
    ticksOf(y0, y1, ys).forEach(v => {
      const y = Math.round(Y(v)) + 0.5;
      el('line', {x1:L, x2:L + pw, y1:y, y2:y, stroke:Math.abs(v) < 1e-9 * ys ? '#c5cad0' : '#ebedf0', 'stroke-width':1}, grid);
      el('line', {x1:L - 4, x2:L, y1:y, y2:y, stroke:'#9aa1a8', 'stroke-width':1}, axes);
      el('text', {class:'tick-y', x:L - 7, y:y + 4, 'font-size':11, fill:'#4a525a', 'text-anchor':'end'}, axes).textContent = fix(v, yd);
    });
    el('rect', {x:L + 0.5, y:TOP + 0.5, width:pw, height:ph, fill:'none', stroke:'#b7bdc4', 'stroke-width':1}, axes);
    el('text', {class:'axis-title-x', x:L + pw / 2, y:H - 6, 'font-size':12, fill:'#2b3035', 'text-anchor':'middle'}, axes).textContent = 't [s]';
    el('text', {class:'axis-title-y', x:0, y:0, 'font-size':12, fill:'#2b3035', 'text-anchor':'middle', transform:'translate(16,' + (TOP + ph / 2) + ') rotate(-90)'}, axes).textContent = o.label + ' [' + o.unit + ']';
    const title = el('text', {class:'plot-title', x:L, y:18, 'font-size':12.5, fill:'#1d232a'}, svg);
    el('tspan', {'font-weight':600}, title).textContent = o.title;
    if (o.note) el('tspan', {fill:'#c0392b', 'font-size':11, dx:10}, title).textContent = o.note;
    (o.limits || []).forEach(l => el('line', {x1:L, x2:L + pw, y1:Y(l), y2:Y(l), stroke:'#c0392b', 'stroke-width':1, 'stroke-dasharray':'5,4', 'stroke-opacity':0.7}, svg));
    o.series.forEach(s => el('polyline', {points:F.map((f, k) => X(f.t).toFixed(1) + ',' + Y(s.v[k]).toFixed(1)).join(' '), fill:'none', stroke:s.colour, 'stroke-width':1.6, 'stroke-linejoin':'round'}, svg));
    const cursor = el('line', {class:'cursor', x1:X(0), x2:X(0), y1:TOP, y2:TOP + ph, stroke:'#d0342c', 'stroke-width':1, 'stroke-opacity':0.8}, svg);
    const dots = o.series.map(s => el('circle', {r:3, fill:s.colour, stroke:'#fff', 'stroke-width':1}, svg));
    // legend with the values at the cursor, right-aligned above the plot
    const read = el('text', {class:'readout', x:L + pw, y:18, 'font-size':11.5, 'text-anchor':'end', fill:'#2b3035'}, svg);
    const vals = o.series.map((s, j) => {
      el('tspan', {fill:s.colour, dx:j ? 14 : 0}, read).textContent = '\u25a0 ';
      el('tspan', {}, read).textContent = s.name + ' = ';
      const v = el('tspan', {class:'num'}, read);
      return v;
    });
    el('tspan', {fill:'#68727d'}, read).textContent = ' ' + o.unit;
    const seek = e => { const r = svg.getBoundingClientRect(), t = (e.clientX - r.left - L) / pw * T; let k = 0;
                        F.forEach((f, i) => { if (Math.abs(f.t - t) < Math.abs(F[k].t - t)) k = i; }); slider.value = k; show(k); };
    svg.addEventListener('pointerdown', e => { seek(e); svg.setPointerCapture(e.pointerId); });
    svg.addEventListener('pointermove', e => { if (e.buttons & 1) seek(e); });
    return k => {
      const x = X(F[k].t); cursor.setAttribute('x1', x); cursor.setAttribute('x2', x);
      o.series.forEach((s, j) => { dots[j].setAttribute('cx', x); dots[j].setAttribute('cy', Y(s.v[k])); vals[j].textContent = fix(s.v[k], yd + 1); });
    };
  }

  function show(k){
    const f = F[k];
    structure.setAttribute('points', pts(f.points));
    endA.setAttribute('cx', f.points[0][0]); endA.setAttribute('cy', -f.points[0][1]);
    const p = [D.target[0] + D.target_velocity[0]*f.t, D.target[1] + D.target_velocity[1]*f.t], s = 7*w;
    target.setAttribute('d', 'M'+(p[0]-s)+','+(-p[1])+'L'+p[0]+','+(-p[1]-s)+'L'+(p[0]+s)+','+(-p[1])+'L'+p[0]+','+(-p[1]+s)+'Z');
    label.textContent = 't = ' + f.t.toFixed(2) + ' s of ' + T.toFixed(2) + ' s';
    plots.forEach(u => u(k));
  }
  slider.addEventListener('input', () => show(+slider.value));
  let timer = null;
  play.addEventListener('click', () => {
    if (timer) { clearInterval(timer); timer = null; play.textContent = 'play'; return; }
    play.textContent = 'pause';
    timer = setInterval(() => { let k = +slider.value + 1; if (k >= F.length) k = 0; slider.value = k; show(k); }, 40);
  });
  show(0);
}

// ================================================================ campaign page
// summary.md: sections of headings, paragraphs, lists and pipe tables.
function parseMarkdown(text){
  const out = []; let sec = {heading:'', level:0, blocks:[]}; out.push(sec);
  const lines = text.split('\n');
  for (let i = 0; i < lines.length; ++i) {
    const s = lines[i].trim();
    if (!s) continue;
    const h = /^(#+)\s+(.*)$/.exec(s);
    if (h) { sec = {heading:h[2], level:h[1].length, blocks:[]}; out.push(sec); continue; }
    if (s[0] === '|') {
      const rows = [];
      for (; i < lines.length && lines[i].trim()[0] === '|'; ++i) {
        const cells = lines[i].trim().replace(/^\||\|$/g, '').split('|').map(c => c.trim());
        if (!cells.every(c => /^:?-+:?$/.test(c))) rows.push(cells);
      }
      --i; sec.blocks.push({type:'table', rows}); continue;
    }
    if (s.startsWith('- ')) { const last = sec.blocks[sec.blocks.length - 1]; if (last && last.type === 'list') last.items.push(s.slice(2)); else sec.blocks.push({type:'list', items:[s.slice(2)]}); continue; }
    sec.blocks.push({type:'p', text:s});
  }
  return out;
}
function inline(parent, text){  // **bold** only
  text.split(/(\*\*[^*]+\*\*)/).forEach(part => { if (/^\*\*.*\*\*$/.test(part)) html('strong', {}, parent, part.slice(2, -2)); else if (part) parent.append(part); });
}
// A pipe table with metre columns shown in millimetres (header "[m]" -> "[mm]", "[m/s]" -> "[mm/s]");
// columns without numbers are left-aligned; extra {at, head, cell}: column `at` is drawn by cell(td, row).
function mdTable(parent, rows, extra){
  const head = rows[0].map(h => h.replace(/\[m\]/, '[mm]').replace(/\[m\/s\]/, '[mm/s]'));
  const scale = rows[0].map(h => /\[m\]|\[m\/s\]/.test(h) ? 1000 : 1);
  const text = head.map((h, i) => rows.slice(1).every(r => !/^[-+]?\d/.test(r[i] || '')));
  if (extra) head[extra.at] = extra.head;
  const wrap = html('div', {class:'scroll'}, parent), body = table(wrap, head);
  body.parentNode.querySelectorAll('thead th').forEach((th, i) => { if (text[i] && i) th.classList.add('txt'); });
  rows.slice(1).forEach(r => {
    const tr = html('tr', {}, body);
    r.forEach((c, i) => {
      const td = html('td', {}, tr), v = Number(c);
      if (text[i]) td.classList.add('txt');
      if (extra && i === extra.at) extra.cell(td, r);
      else if (scale[i] !== 1 && c !== '' && isFinite(v)) { td.textContent = fix(v * scale[i], sigDecimals(v * scale[i], 4)); if (v < 0) td.classList.add('bad'); }
      else td.textContent = c === '-' ? DASH : c;
    });
  });
}

function benchSummary(panel, cards){
  const S = parseMarkdown(D.summary_md);
  const find = re => S.find(s => re.test(s.heading));
  const interrupted = /\*\*Interrupted\*\*/.test(D.summary_md);
  let c = card(cards, 'Status');
  badge(html('div', {class:'big'}, c), 'status', interrupted ? 'interrupted' : 'completed', interrupted ? 'bad' : 'ok');
  const problems = new Set(D.rows.map(r => r[D.header.indexOf('problem')]));
  html('div', {class:'line'}, c, problems.size + ' problems, ' + D.rows.length + ' runs');
  c = card(cards, 'Best success rate');
  const W = D.wilson || {}, ms = Object.keys(W);
  if (ms.length) {
    const best = ms.reduce((a, m) => W[m].docked / W[m].runs > W[a].docked / W[a].runs ? m : a, ms[0]);
    value(html('div', {class:'big'}, c), 'best_rate', 100 * W[best].docked / W[best].runs, 1, '%');
    html('div', {class:'line'}, c, best + ': ' + W[best].docked + ' of ' + W[best].runs + ' runs docked');
  } else value(html('div', {class:'big'}, c), 'best_rate', null, 1, '', 'no runs');
  const only = find(/^Problems where only the planner docks/);
  c = card(cards, 'Only the planner docks');
  const n = only ? /\((\d+)\)/.exec(only.heading) : null;
  value(html('div', {class:'big'}, c), 'only_planner', n ? +n[1] : null, 0, n && +n[1] === 1 ? 'problem' : 'problems', 'not in summary.md');
  const items = only ? [].concat(...only.blocks.filter(b => b.type === 'list').map(b => b.items)) : [];
  items.slice(0, 3).forEach(it => html('div', {class:'note'}, c, it));
  if (items.length > 3) html('div', {class:'note'}, c, '\u2026 ' + (items.length - 3) + ' more below');
  html('h3', {}, panel, 'Per method (success rate with its 95 % Wilson score interval)');
  const per = find(/^Per method/), tbl = per ? per.blocks.find(b => b.type === 'table') : null;
  if (!tbl) html('div', {class:'reason'}, panel, DASH + ' summary.md has no per-method table');
  else mdTable(panel, tbl.rows, {at:tbl.rows[0].indexOf('success rate'), head:'success rate [%] (95 % Wilson)', cell:(td, r) => {
    const x = W[r[0]];
    if (!x) { value(td, r[0] + '.success_rate', null, 1, '', 'no runs'); return; }
    value(td, r[0] + '.success_rate', 100 * x.docked / x.runs, 1, '');
    td.append('  ['); value(td, r[0] + '.wilson_low', 100 * x.low, 1, ''); td.append(', '); value(td, r[0] + '.wilson_high', 100 * x.high, 1, ''); td.append(']');
  }});
  const top = S.find(s => s.level === 1);
  if (top) top.blocks.filter(b => b.type === 'p').forEach(b => inline(html('p', {class:'foot'}, panel), b.text));
  // the sections drawn below the panel: all but the per-method table and a list the card shows whole
  return S.filter(s => s.level === 2 && s !== per && !(s === only && items.length <= 3));
}

function montecarloSummary(panel, cards, S){
  const M = S.methods || {}, N = S.nominal_plan || {};
  let c = card(cards, 'Status');
  badge(html('div', {class:'big'}, c), 'status', S.status || '?', S.status === 'completed' ? 'ok' : 'bad');
  html('div', {class:'line'}, c, (S.problem || '') + ': ' + S.runs + ' dispersed runs' + (S.requested_runs && S.requested_runs !== S.runs ? ' of ' + S.requested_runs : ''));
  html('div', {class:'note'}, c, 'seed ' + S.seed + ' \u00b7 drive ' + get(S, 'dispersions.drive'));
  c = card(cards, 'Nominal plan (' + (N.objective || '?') + ' objective)');
  value(html('div', {class:'big'}, c), 'nominal_duration', N.duration, 3, 's', 'no nominal plan');
  let l = html('div', {class:'line'}, c, 'v_n '); value(l, 'nominal_v_n', isNum(N.normal_speed) ? 1000 * N.normal_speed : null, 2, 'mm/s');
  if (Array.isArray(N.window)) { l.append(' in ['); value(l, 'window_min', 1000 * N.window[0], 2, ''); l.append(', '); value(l, 'window_max', 1000 * N.window[1], 2, 'mm/s'); l.append(']'); }
  l = html('div', {class:'line'}, c, 'impulse '); value(l, 'nominal_impulse', N.impulse, 'sig', 'N s');
  c = card(cards, 'Docked [%] (95 % Wilson)');
  Object.keys(M).forEach(m => {
    const r = M[m], line = html('div', {class:'line'}, c), ci = r.docked_rate_wilson95;
    html('span', {style:'display:inline-block;min-width:96px'}, line, label(m));
    value(html('strong', {}, line), m + '.docked_rate_card', isNum(r.docked_rate) ? 100 * r.docked_rate : null, 1, '', 'no runs');
    if (Array.isArray(ci)) html('span', {class:'unit'}, line, '  [' + fix(100 * ci[0], 1) + ', ' + fix(100 * ci[1], 1) + ']');
  });
  html('h3', {}, panel, 'Success rates (95 % Wilson score interval)');
  let body = table(panel, ['method', 'captured', 'capture rate [%]', 'docked', 'docked rate [%]', 'statuses']);
  function rate(td, m, key){
    const r = M[m], v = r[key + '_rate'], ci = r[key + '_rate_wilson95'];
    value(td, m + '.' + key + '_rate', isNum(v) ? 100 * v : null, 1, '', 'no runs');
    if (Array.isArray(ci)) { td.append('  ['); value(td, m + '.' + key + '_low', 100 * ci[0], 1, ''); td.append(', '); value(td, m + '.' + key + '_high', 100 * ci[1], 1, ''); td.append(']'); }
  }
  Object.keys(M).forEach(m => {
    const r = M[m], tr = html('tr', {}, body);
    html('td', {}, tr, label(m));
    value(html('td', {}, tr), m + '.captured', r.captured, 0, ''); rate(html('td', {}, tr), m, 'capture');
    value(html('td', {}, tr), m + '.docked', r.docked, 0, ''); rate(html('td', {}, tr), m, 'docked');
    html('td', {class:'wrap'}, tr, Object.entries(r.statuses || {}).map(e => e[0].replace(/_/g, ' ') + ' ' + e[1]).join(', '));
  });
  html('h3', {}, panel, 'Percentiles (type 7; time, v_n and impulse over the captured runs)');
  const metrics = [['time', 'time [s]', 1, 3], ['normal_speed', 'contact v_n [mm/s]', 1000, 2], ['impulse', 'impulse [N s]', 1, 'sig'],
                   ['min_clearance', 'min clearance [mm]', 1000, 2], ['final_error', 'final error [mm]', 1000, 2], ['frame_rotation_deg', 'frame rotation [deg]', 1, 2]];
  const head = ['']; Object.keys(M).forEach(() => ['p5', 'p50', 'p95'].forEach(p => head.push(p)));
  body = table(html('div', {class:'scroll'}, panel), head);
  const grp = html('tr', {}), thead = body.parentNode.querySelector('thead');
  html('th', {}, grp);
  Object.keys(M).forEach(m => html('th', {class:'grp', colspan:3}, grp, label(m)));
  thead.insertBefore(grp, thead.firstChild);
  metrics.forEach(([k, name, s, d]) => {
    const tr = html('tr', {}, body); html('td', {}, tr, name);
    Object.keys(M).forEach(m => ['p5', 'p50', 'p95'].forEach(p => {
      const v = get(M[m], k + '.' + p), td = html('td', {}, tr);
      value(td, m + '.' + k + '.' + p, isNum(v) ? s * v : null, d, '', 'no captured run');
      if (k === 'min_clearance' && isNum(v) && v < 0) td.classList.add('bad');
    }));
  });
}
function label(m){ return {tracker:'tracker', resolved_rate:'resolved-rate', resolved_rate_limited:'resolved-rate within max_accel'}[m] || m; }

function campaignView(){
  const panel = html('section', {id:'summary', class:'panel'}, app);
  html('h2', {}, panel, 'Summary');
  const cards = html('div', {class:'cards'}, panel);
  let sections = [];
  if (D.summary_missing) html('div', {class:'reason', 'data-field':'summary_missing'}, panel, DASH + ' ' + D.summary_missing);
  else if (D.kind === 'bench') sections = benchSummary(panel, cards);
  else montecarloSummary(panel, cards, D.summary_json);
  // summary.md's other sections (per problem, compute time), formatted
  sections.forEach(s => {
    const sec = html('section', {class:'panel md'}, app);
    html('h2', {}, sec, s.heading);
    s.blocks.forEach(b => {
      if (b.type === 'table') mdTable(sec, b.rows);
      else if (b.type === 'list') { const ul = html('ul', {}, sec); b.items.forEach(it => inline(html('li', {}, ul), it)); }
      else inline(html('p', {}, sec), b.text);
    });
  });
  if (D.charts.length) {
    const sec = html('section', {class:'panel'}, app);
    html('h2', {}, sec, 'Charts');
    // every chart names its clip path "plot": the ids get the chart's index so that each refers to its own
    D.charts.forEach((c, k) => { const d = html('div', {class:'chart'}, sec);
      d.innerHTML = c.replace(/id="([^"]+)"/g, 'id="c' + k + '-$1"').replace(/url\(#([^)]+)\)/g, 'url(#c' + k + '-$1)'); });
  }
  const sec = html('section', {class:'panel'}, app);
  html('h2', {}, sec, 'Runs (click one for all of its fields)');
  const detail = html('pre', {id:'detail'}, sec, 'no run selected');
  const keep = D.header.map((h, i) => i).filter(i => D.header.length <= 14 || /^(problem|method|seed|status|docked|failure|time|run|tracker_status|tracker_time|tracker_v_n|resolved_rate_status|resolved_rate_time|resolved_rate_v_n)/.test(D.header[i]));
  const wrap = html('div', {class:'scroll'}, sec), tbl = html('table', {id:'runs'}, wrap), hr = html('tr', {}, tbl);
  keep.forEach(i => html('th', {}, hr, D.header[i]));
  D.rows.forEach((r, k) => {
    const tr = html('tr', {class:'run', 'data-run':k}, tbl);
    keep.forEach(i => html('td', {}, tr, r[i]));
    tr.addEventListener('click', () => {
      tbl.querySelectorAll('tr.sel').forEach(x => x.classList.remove('sel')); tr.classList.add('sel');
      detail.textContent = D.header.map((h, i) => h + ' = ' + r[i]).join('\n');
    });
  });
}

if (D.kind === 'plan') planView(); else campaignView();
})();
</script></body></html>
)HTML";
}

}  // namespace symdock

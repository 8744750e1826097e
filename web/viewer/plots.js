// Rolling plots (uPlot) of the last 10 s: the joint errors; the estimated
// external force against the contact threshold and release level, with the
// true contact force, contact mode as shaded bands, true contact as a strip,
// and contact-mode entries and exits as markers; one joint's motor, elastic
// and external torques. In compare mode the second world's series are drawn
// dashed beside the first's. The legends show the latest values (the values
// under the cursor while it is over a plot).

import uPlot from 'uplot';

export const kWindow_s = 10;
const kRedrawInterval_ms = 50;
// An entry with no true contact this long before it counts as false (the
// lookback of metrics.json's detection.false_triggers).
export const kFalseEntryLookback_s = 0.1;
const kJointColors = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f'];
const kModeFill = 'rgba(255, 127, 14, 0.16)';
const kCompareModeFill = 'rgba(74, 95, 176, 0.55)';
const kContactStrip = 'rgba(214, 39, 40, 0.75)';

function jointColor(i) {
  return kJointColors[i % kJointColors.length];
}

function lastValue(column) {
  for (let i = column.length - 1; i >= 0; --i) if (column[i] != null) return column[i];
  return null;
}

function format(v, digits) {
  if (v == null || !Number.isFinite(v)) return '–';
  return v.toFixed(digits);
}

// Runs of true values in a column as [from, to] index pairs.
function runs(column) {
  const out = [];
  let start = -1;
  for (let i = 0; i < column.length; ++i) {
    if (column[i] && start < 0) start = i;
    if (!column[i] && start >= 0) {
      out.push([start, i - 1]);
      start = -1;
    }
  }
  if (start >= 0) out.push([start, column.length - 1]);
  return out;
}

// A plot: series = [{label, color, dash, width, digits, get(frame) -> number|null}];
// extras = {key: get(frame)} kept beside the series (for the plugins).
class RollingPlot {
  constructor(host, yLabel, series, { extras = {}, plugins = [], range = null, distr = 1 } = {}) {
    this.host = host;
    this.series = series;
    this.extras = extras;
    this.columns = [[], ...series.map(() => [])];
    this.extra = Object.fromEntries(Object.keys(extras).map((k) => [k, []]));
    const y = { auto: true };
    if (range) y.range = range;
    if (distr === 4) {
      y.distr = 4;
      y.asinh = 1;
    }
    const opts = {
      width: Math.max(200, host.clientWidth),
      height: this.plotHeight(),
      scales: { x: { time: false }, y },
      axes: [{ size: 28, space: 40 }, { label: yLabel, size: 50, labelSize: 14, space: 18 }],
      legend: { live: true },
      cursor: { drag: { x: false, y: false } },
      plugins,
      series: [
        { label: 't (s)', value: (u, v, si, idx) => format(idx == null ? lastValue(u.data[0]) : v, 2) },
        ...series.map((s) => ({
          label: s.label,
          points: { show: false },
          stroke: s.color,
          width: s.width || 1.5,
          dash: s.dash,
          value: (u, v, si, idx) => format(idx == null ? lastValue(u.data[si]) : v, s.digits ?? 3),
        })),
      ],
    };
    this.plot = new uPlot(opts, this.columns, host);
    this.plot.owner = this;
    this.resize();
    // A legend that wraps onto another line (compare mode, a window made
    // narrower) shrinks the plotting area at once instead of overflowing
    // its box until the next measurement.
    if (typeof ResizeObserver === 'function') {
      const legend = this.plot.root.querySelector('.u-legend');
      // Resized in the next animation frame, outside the observer's delivery
      // (a size changed inside it would be reported as a loop).
      this.legendObserver = new ResizeObserver(() => {
        if (this.resizeQueued) return;
        this.resizeQueued = true;
        requestAnimationFrame(() => {
          this.resizeQueued = false;
          if (this.plot) this.resize();
        });
      });
      if (legend) this.legendObserver.observe(legend);
      this.legendObserver.observe(host);
    }
  }

  // The plotting area: what the host leaves after the legend.
  plotHeight() {
    const extra = this.plot ? this.plot.root.offsetHeight - this.plot.height : 40;
    return Math.max(40, this.host.clientHeight - extra);
  }

  resize() {
    if (!this.host.clientWidth) return; // folded
    const width = Math.max(200, this.host.clientWidth);
    const height = this.plotHeight();
    if (width !== this.plot.width || height !== this.plot.height) this.plot.setSize({ width, height });
  }

  push(frame) {
    const t = frame.t;
    const ts = this.columns[0];
    // A time going backwards is a reset or a new scenario: start over.
    if (ts.length && t < ts[ts.length - 1]) this.clear();
    ts.push(t);
    this.series.forEach((s, i) => {
      const v = s.get(frame);
      this.columns[i + 1].push(v == null || !Number.isFinite(v) ? null : v);
    });
    for (const [k, get] of Object.entries(this.extras)) this.extra[k].push(get(frame));
    let drop = 0;
    while (drop < ts.length && ts[drop] < t - kWindow_s) drop++;
    if (drop) {
      for (const c of this.columns) c.splice(0, drop);
      for (const c of Object.values(this.extra)) c.splice(0, drop);
    }
  }

  clear() {
    for (const c of this.columns) c.length = 0;
    for (const c of Object.values(this.extra)) c.length = 0;
  }

  draw(now = performance.now()) {
    if (this.host.classList.contains('hidden') || this.host.closest('.folded')) return;
    // The legend's height settles only once the page is laid out, and moves
    // when its values wrap; measuring costs a layout, so once a second.
    if (!(now - this.lastResize < 1000)) {
      this.lastResize = now;
      this.resize();
    }
    this.plot.setData(this.columns);
    if (this.plot.cursor.idx == null) this.plot.setLegend({ idx: null });
  }

  // The latest value of series i (for the tests and the figures).
  latest(i) {
    return lastValue(this.columns[i + 1]);
  }

  destroy() {
    if (this.legendObserver) this.legendObserver.disconnect();
    this.plot.destroy();
  }
}

// The force axis: 'clip' keeps the threshold, the release level and the bulk
// of the forces in view and cuts short impacts (marked with their peak);
// 'full' shows everything; 'symlog' (an asinh axis, linear below 1 N) shows
// both.
function forceRange(mode) {
  return (u, dataMin, dataMax) => {
    const plot = u.owner;
    if (mode !== 'clip' || !plot) return [0, Math.max(1, dataMax * 1.05)];
    const values = [];
    let threshold = 0;
    for (let s = 1; s < u.data.length; ++s) {
      const column = u.data[s];
      const kind = plot.series[s - 1].kind;
      for (const v of column) {
        if (v == null) continue;
        if (kind === 'level') threshold = Math.max(threshold, v);
        else values.push(v);
      }
    }
    values.sort((a, b) => a - b);
    const p90 = values.length ? values[Math.floor(0.9 * (values.length - 1))] : 0;
    const top = Math.max(1, 1.6 * threshold, 1.3 * p90);
    plot.clipTop = dataMax > top * 1.02 ? top : null;
    return [0, plot.clipTop != null ? top : Math.max(top, dataMax * 1.05)];
  };
}

// Shading, strips and markers of the force plot, drawn under the series.
function thresholdPlugin() {
  return {
    hooks: {
      drawClear: (u) => {
        const plot = u.owner;
        if (!plot || !plot.extra.mode) return;
        const ctx = u.ctx;
        const { left, top, width, height } = u.bbox;
        const ts = u.data[0];
        const x = (i) => u.valToPos(ts[i], 'x', true);
        const edge = (i, side) => {
          // Half way to the neighbouring sample, so that one frame shows.
          const j = Math.min(ts.length - 1, Math.max(0, i + side));
          return (x(i) + x(j)) / 2 + (j === i ? side * 1 : 0);
        };
        ctx.save();
        ctx.beginPath();
        ctx.rect(left, top, width, height);
        ctx.clip();
        const px = devicePixelRatio;
        for (const [a, b] of runs(plot.extra.mode)) {
          ctx.fillStyle = kModeFill;
          const x0 = edge(a, -1);
          ctx.fillRect(x0, top, edge(b, 1) - x0, height);
        }
        const strip = 6 * px;
        for (const [a, b] of runs(plot.extra.contact)) {
          ctx.fillStyle = kContactStrip;
          const x0 = edge(a, -1);
          ctx.fillRect(x0, top + height - strip, edge(b, 1) - x0, strip);
        }
        if (plot.extra.compareMode) {
          for (const [a, b] of runs(plot.extra.compareMode)) {
            ctx.fillStyle = kCompareModeFill;
            const x0 = edge(a, -1);
            ctx.fillRect(x0, top, edge(b, 1) - x0, strip);
          }
        }
        ctx.restore();
      },
      draw: (u) => {
        const plot = u.owner;
        if (!plot || !plot.extra.mode) return;
        const ctx = u.ctx;
        const { left, top, width, height } = u.bbox;
        const ts = u.data[0];
        const px = devicePixelRatio;
        ctx.save();
        ctx.beginPath();
        ctx.rect(left, top, width, height);
        ctx.clip();
        ctx.font = `${11 * px}px system-ui, sans-serif`;
        ctx.textBaseline = 'top';
        const marks = plot.entryMarks();
        // Every entry and exit gets its line; labels only where there is room.
        let lastLabel = -Infinity;
        for (const m of marks) {
          const xm = u.valToPos(m.t, 'x', true);
          ctx.strokeStyle = m.exit ? '#2ca02c' : m.false ? '#b0006d' : '#e65100';
          ctx.lineWidth = (m.exit ? 1 : 2) * px;
          ctx.setLineDash(m.exit ? [3 * px, 3 * px] : []);
          ctx.beginPath();
          ctx.moveTo(xm, top);
          ctx.lineTo(xm, top + height);
          ctx.stroke();
          if (m.exit || xm - lastLabel < 34 * px) continue;
          lastLabel = xm;
          ctx.fillStyle = ctx.strokeStyle;
          ctx.textBaseline = 'bottom';
          ctx.fillText(m.false ? '✕ in' : 'in', xm + 2 * px, top + height - 8 * px);
        }
        ctx.setLineDash([]);
        // Values above a clipped axis: a mark with the peak of each run over
        // the top, the largest first, one label per 60 px.
        if (plot.clipTop != null) {
          const peaks = [];
          for (let s = 1; s < u.data.length; ++s) {
            if (plot.series[s - 1].kind === 'level') continue;
            const column = u.data[s];
            for (const [a, b] of runs(column.map((v) => v != null && v > plot.clipTop))) {
              let k = a;
              for (let i = a; i <= b; ++i) if (column[i] > column[k]) k = i;
              peaks.push({ x: u.valToPos(ts[k], 'x', true), v: column[k], color: plot.series[s - 1].color });
            }
          }
          peaks.sort((p, q) => q.v - p.v);
          const placed = [];
          ctx.textBaseline = 'top';
          for (const p of peaks) {
            ctx.fillStyle = p.color;
            ctx.beginPath();
            ctx.moveTo(p.x, top + 1 * px);
            ctx.lineTo(p.x - 5 * px, top + 9 * px);
            ctx.lineTo(p.x + 5 * px, top + 9 * px);
            ctx.closePath();
            ctx.fill();
            if (placed.length >= 6 || placed.some((x) => Math.abs(x - p.x) < 60 * px)) continue;
            placed.push(p.x);
            ctx.fillText(`${p.v.toFixed(0)} N`, p.x + 6 * px, top + 1 * px);
          }
        }
        ctx.restore();
      },
    },
  };
}

export class Plots {
  constructor(hosts) {
    this.hosts = hosts;
    this.joints = [];
    this.compare = false;
    this.torqueJoint = 1;
    this.forceScale = 'clip';
    this.plots = [];
    this.dirty = false;
    this.lastDraw = 0;
    const observer = new ResizeObserver(() => {
      this.plots.forEach((p) => {
        p.lastResize = undefined;
      });
      this.dirty = true;
    });
    Object.values(hosts).forEach((h) => observer.observe(h));
    const tick = (now) => {
      if (this.dirty && now - this.lastDraw > kRedrawInterval_ms) {
        this.plots.forEach((p) => p.draw(now));
        this.dirty = false;
        this.lastDraw = now;
      }
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }

  // Rebuilds the plots for a set of joint names, compare mode on or off, the
  // joint (0-based) whose torques are shown, and the force axis.
  configure({ joints = this.joints, compare = this.compare, torqueJoint = this.torqueJoint,
    forceScale = this.forceScale } = {}) {
    const same = joints.join() === this.joints.join() && compare === this.compare &&
      torqueJoint === this.torqueJoint && forceScale === this.forceScale && this.plots.length;
    if (same) return;
    const kept = this.plots.length ? this.plots.map((p) => ({ columns: p.columns, extra: p.extra })) : null;
    const keepData = kept && joints.join() === this.joints.join() && compare === this.compare;
    this.joints = joints;
    this.compare = compare;
    this.forceScale = forceScale;
    this.torqueJoint = Math.min(torqueJoint, Math.max(0, joints.length - 1));
    this.plots.forEach((p) => p.destroy());
    const n = joints.length;
    const worlds = compare ? [['', (f) => f], [' cmp', (f) => f.compare]] : [['', (f) => f]];
    const pick = (sel, fn) => (f) => {
      const w = sel(f);
      return w ? fn(w) : null;
    };

    const errorSeries = [];
    worlds.forEach(([suffix, sel], w) => {
      for (let i = 0; i < n; ++i) {
        errorSeries.push({
          label: `e${i + 1}${suffix}`, color: jointColor(i), dash: w ? [6, 4] : undefined, digits: 4,
          get: pick(sel, (s) => (s.joint_error ? s.joint_error[i] : null)),
        });
      }
    });

    const forceSeries = [];
    worlds.forEach(([suffix, sel], w) => {
      const dash = w ? [6, 4] : undefined;
      forceSeries.push({ label: `‖F̂ext‖${suffix}`, color: '#1f77b4', width: 2, dash, digits: 2,
        get: pick(sel, (s) => s.f_ext_hat_norm) });
      forceSeries.push({ label: `‖F‖ true${suffix}`, color: '#d62728', dash, digits: 2,
        get: pick(sel, (s) => s.f_contact_true_norm) });
    });
    forceSeries.push({ label: 'threshold', color: '#ff7f0e', dash: [4, 3], width: 2, kind: 'level', digits: 2,
      get: (f) => threshold(f).enter });
    forceSeries.push({ label: 'release', color: '#2ca02c', dash: [4, 3], width: 2, kind: 'level', digits: 2,
      get: (f) => threshold(f).release });
    const forceExtras = {
      mode: (f) => !!f.contact_mode,
      contact: (f) => !!f.in_contact,
      detection: (f) => f.detection || null,
    };
    if (compare) forceExtras.compareMode = (f) => !!(f.compare && f.compare.contact_mode);

    const j = this.torqueJoint;
    const torqueSeries = [];
    worlds.forEach(([suffix, sel], w) => {
      const dash = w ? [6, 4] : undefined;
      const at = (key) => pick(sel, (s) => (s[key] ? s[key][j] : null));
      torqueSeries.push({ label: `τm${suffix}`, color: '#1f77b4', dash, get: at('tau_m') });
      torqueSeries.push({ label: `τel est.${suffix}`, color: '#2ca02c', dash, get: at('tau_el_hat') });
      torqueSeries.push({ label: `τext est.${suffix}`, color: '#d62728', dash, get: at('tau_ext_hat') });
    });

    const force = new RollingPlot(this.hosts.force, 'N', forceSeries, {
      extras: forceExtras,
      plugins: [thresholdPlugin()],
      range: forceScale === 'symlog' ? undefined : forceRange(forceScale),
      distr: forceScale === 'symlog' ? 4 : 1,
    });
    force.entryMarks = () => entryMarks(force.columns[0], force.extra.mode, force.extra.contact, force.extra.detection);
    this.plots = [
      new RollingPlot(this.hosts.jointError, 'rad', errorSeries),
      force,
      new RollingPlot(this.hosts.torque, 'Nm', torqueSeries),
    ];
    this.force = force;
    if (keepData) {
      this.plots.forEach((p, i) => {
        p.columns.splice(0, p.columns.length, ...kept[i].columns);
        Object.assign(p.extra, kept[i].extra);
      });
      this.dirty = true;
    }
  }

  push(frame) {
    this.plots.forEach((p) => p.push(frame));
    this.dirty = true;
  }

  clear() {
    this.plots.forEach((p) => p.clear());
    this.dirty = true;
  }

  // The window of `frames` (sorted by t) that ends at index k: for replay.
  showWindow(frames, k) {
    this.clear();
    if (!frames.length) return;
    const tEnd = frames[k].t;
    let i = k;
    while (i > 0 && frames[i - 1].t >= tEnd - kWindow_s) i--;
    for (; i <= k; ++i) this.plots.forEach((p) => p.push(frames[i]));
    this.dirty = true;
  }
}

// The contact threshold of a frame: the supervisor's levels when the stream
// has them, else the frame's own.
export function threshold(f) {
  const s = f.supervisor;
  // A supervisor that judges per joint has no Cartesian level (null).
  if (s && s.threshold_N === null) return { enter: null, release: null };
  const enter = s && Number.isFinite(s.threshold_N) ? s.threshold_N : f.threshold_N;
  const release = s && Number.isFinite(s.release_N) ? s.release_N : f.release_N;
  return { enter: Number.isFinite(enter) ? enter : null, release: Number.isFinite(release) ? release : null };
}

// Entries into and exits from contact mode in a window of frames. The
// server's detection figures name the period of the latest entry and exit
// and whether the entry was false (no true contact in the
// kFalseEntryLookback_s before it), exactly; without them the frames'
// transitions stand in (to a frame), judged by the frames' in_contact.
function entryMarks(ts, mode, contact, detection) {
  const marks = [];
  if (!ts.length) return marks;
  const t0 = ts[0];
  if (detection && detection.some((d) => d)) {
    let entry = null;
    let exit = null;
    for (const d of detection) {
      if (!d) continue;
      if (d.last_entry_s != null && d.last_entry_s !== entry) {
        entry = d.last_entry_s;
        if (entry >= t0) marks.push({ t: entry, false: !!d.last_entry_false });
      }
      if (d.last_exit_s != null && d.last_exit_s !== exit) {
        exit = d.last_exit_s;
        if (exit >= t0) marks.push({ t: exit, exit: true });
      }
    }
    return marks;
  }
  let lastContact = -Infinity;
  for (let i = 0; i < ts.length; ++i) {
    if (contact[i]) lastContact = ts[i];
    if (i === 0) continue;
    if (mode[i] && !mode[i - 1]) marks.push({ t: ts[i], false: ts[i] - lastContact > kFalseEntryLookback_s });
    if (!mode[i] && mode[i - 1]) marks.push({ t: ts[i], exit: true });
  }
  return marks;
}

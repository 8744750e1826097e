// Rolling plots (uPlot) of the last 10 s: the joint errors, the estimated
// external force against the contact threshold and release level and the true
// contact force, and one joint's motor, elastic and external torques. In
// compare mode the second world's series are drawn dashed beside the first's.

import uPlot from 'uplot';

export const kWindow_s = 10;
const kRedrawInterval_ms = 50;
const kJointColors = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f'];

function jointColor(i) {
  return kJointColors[i % kJointColors.length];
}

// A plot: series = [{label, color, dash, get(frame) -> number|null}].
class RollingPlot {
  constructor(host, title, yLabel, series) {
    this.host = host;
    this.series = series;
    this.columns = [[], ...series.map(() => [])];
    const opts = {
      title,
      width: Math.max(200, host.clientWidth),
      height: this.plotHeight(),
      scales: { x: { time: false } },
      axes: [{ label: 't (s)' }, { label: yLabel, size: 60, space: 20 }],
      legend: { live: true },
      series: [
        { label: 't (s)', value: (u, v) => (v == null ? '–' : v.toFixed(2)) },
        ...series.map((s) => ({
          label: s.label,
          stroke: s.color,
          width: s.width || 1.5,
          dash: s.dash,
          value: (u, v) => (v == null ? '–' : v.toFixed(3)),
        })),
      ],
    };
    this.plot = new uPlot(opts, this.columns, host);
    this.resize();
  }

  // The plotting area: what the host leaves after the title and the legend.
  plotHeight() {
    const extra = this.plot ? this.plot.root.offsetHeight - this.plot.height : 80;
    return Math.max(100, this.host.clientHeight - extra);
  }

  resize() {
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
    let drop = 0;
    while (drop < ts.length && ts[drop] < t - kWindow_s) drop++;
    if (drop) for (const c of this.columns) c.splice(0, drop);
  }

  clear() {
    for (const c of this.columns) c.length = 0;
  }

  draw() {
    // The legend's height settles only once the page is laid out.
    this.resize();
    this.plot.setData(this.columns);
  }

  destroy() {
    this.plot.destroy();
  }
}

export class Plots {
  constructor(hosts) {
    this.hosts = hosts;
    this.joints = [];
    this.compare = false;
    this.torqueJoint = 1;
    this.plots = [];
    this.dirty = false;
    this.lastDraw = 0;
    const observer = new ResizeObserver(() => this.plots.forEach((p) => p.resize()));
    Object.values(hosts).forEach((h) => observer.observe(h));
    const tick = (now) => {
      if (this.dirty && now - this.lastDraw > kRedrawInterval_ms) {
        this.plots.forEach((p) => p.draw());
        this.dirty = false;
        this.lastDraw = now;
      }
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }

  // Rebuilds the plots for a set of joint names, compare mode on or off, and
  // the joint (0-based) whose torques are shown.
  configure({ joints = this.joints, compare = this.compare, torqueJoint = this.torqueJoint } = {}) {
    const same = joints.join() === this.joints.join() && compare === this.compare &&
      torqueJoint === this.torqueJoint && this.plots.length;
    if (same) return;
    this.joints = joints;
    this.compare = compare;
    this.torqueJoint = Math.min(torqueJoint, Math.max(0, joints.length - 1));
    this.plots.forEach((p) => p.destroy());
    const n = joints.length;
    const worlds = compare ? [['', (f) => f], [' (compare)', (f) => f.compare]] : [['', (f) => f]];
    const pick = (sel, fn) => (f) => {
      const w = sel(f);
      return w ? fn(w) : null;
    };

    const errorSeries = [];
    worlds.forEach(([suffix, sel], w) => {
      for (let i = 0; i < n; ++i) {
        errorSeries.push({
          label: `e${i + 1}${suffix} (rad)`, color: jointColor(i), dash: w ? [6, 4] : undefined,
          get: pick(sel, (s) => (s.joint_error ? s.joint_error[i] : null)),
        });
      }
    });

    const forceSeries = [];
    worlds.forEach(([suffix, sel], w) => {
      const dash = w ? [6, 4] : undefined;
      forceSeries.push({ label: `‖F̂ext‖${suffix} (N)`, color: '#1f77b4', width: 2, dash,
        get: pick(sel, (s) => s.f_ext_hat_norm) });
      forceSeries.push({ label: `‖F contact‖ true${suffix} (N)`, color: '#d62728', dash,
        get: pick(sel, (s) => s.f_contact_true_norm) });
    });
    forceSeries.push({ label: 'threshold (N)', color: '#ff7f0e', dash: [3, 3], get: (f) => f.threshold_N });
    forceSeries.push({ label: 'release (N)', color: '#2ca02c', dash: [3, 3], get: (f) => f.release_N });
    forceSeries.push({ label: 'contact mode (0/1)', color: '#aaaaaa', get: (f) =>
      (f.contact_mode == null ? null : (f.contact_mode ? 1 : 0)) });

    const j = this.torqueJoint;
    const torqueSeries = [];
    worlds.forEach(([suffix, sel], w) => {
      const dash = w ? [6, 4] : undefined;
      const at = (key) => pick(sel, (s) => (s[key] ? s[key][j] : null));
      torqueSeries.push({ label: `τm${suffix} (Nm)`, color: '#1f77b4', dash, get: at('tau_m') });
      torqueSeries.push({ label: `τel est.${suffix} (Nm)`, color: '#2ca02c', dash, get: at('tau_el_hat') });
      torqueSeries.push({ label: `τext est.${suffix} (Nm)`, color: '#d62728', dash, get: at('tau_ext_hat') });
    });

    this.plots = [
      new RollingPlot(this.hosts.jointError, 'Joint errors q_d − q', 'rad', errorSeries),
      new RollingPlot(this.hosts.force, 'External force at the tool', 'N', forceSeries),
      new RollingPlot(this.hosts.torque, `Torques of ${joints[j] || 'joint ' + (j + 1)}`, 'Nm', torqueSeries),
    ];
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

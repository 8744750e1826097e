// The plots of a seabed run report (report.html, written by app/report.cc):
// the paper's Figs. 5-8 from the data embedded in the page. uPlot is inlined
// before this script; nothing is loaded from the network.
(function () {
  'use strict';
  const meta = JSON.parse(document.getElementById('seabed-meta').textContent);
  const data = JSON.parse(document.getElementById('seabed-series').textContent);
  const t = data.t_s;
  const dof = meta.dof;
  const colors = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b'];
  const sync = uPlot.sync('seabed-run');
  const plots = [];

  function dpr() { return window.devicePixelRatio || 1; }

  // Vertical lines at times: [{t_s, label, color, dash}].
  function marks(list) {
    return {
      hooks: {
        draw: [u => {
          const ctx = u.ctx, r = dpr();
          ctx.save();
          ctx.font = (10 * r) + 'px sans-serif';
          ctx.lineWidth = r;
          for (const m of list) {
            if (m.t_s == null || m.t_s < 0) continue;
            const x = u.valToPos(m.t_s, 'x', true);
            if (x < u.bbox.left || x > u.bbox.left + u.bbox.width) continue;
            ctx.strokeStyle = m.color;
            ctx.setLineDash(m.dash ? [5 * r, 4 * r] : []);
            ctx.beginPath();
            ctx.moveTo(x, u.bbox.top);
            ctx.lineTo(x, u.bbox.top + u.bbox.height);
            ctx.stroke();
            if (m.label) {
              ctx.fillStyle = m.color;
              ctx.fillText(m.label, x + 3 * r, u.bbox.top + (m.row || 1) * 12 * r);
            }
          }
          ctx.restore();
        }],
      },
    };
  }

  // Horizontal lines at values of the y scale: [{y, label, color, dash}].
  function levels(list) {
    return {
      hooks: {
        draw: [u => {
          const ctx = u.ctx, r = dpr();
          ctx.save();
          ctx.font = (10 * r) + 'px sans-serif';
          ctx.lineWidth = r;
          for (const l of list) {
            const y = u.valToPos(l.y, 'y', true);
            if (y < u.bbox.top || y > u.bbox.top + u.bbox.height) continue;
            ctx.strokeStyle = l.color;
            ctx.setLineDash(l.dash ? [5 * r, 4 * r] : []);
            ctx.beginPath();
            ctx.moveTo(u.bbox.left, y);
            ctx.lineTo(u.bbox.left + u.bbox.width, y);
            ctx.stroke();
            ctx.fillStyle = l.color;
            ctx.fillText(l.label, u.bbox.left + 4 * r, y - 3 * r);
          }
          ctx.restore();
        }],
      },
    };
  }

  // Shades the spans where flags[k] is 1 (under the lines).
  function band(flags, color) {
    return {
      hooks: {
        drawClear: [u => {
          const ctx = u.ctx;
          ctx.save();
          ctx.fillStyle = color;
          let start = -1;
          for (let k = 0; k <= flags.length; ++k) {
            const on = k < flags.length && flags[k] === 1;
            if (on && start < 0) start = k;
            if (!on && start >= 0) {
              const x0 = u.valToPos(t[start], 'x', true);
              const x1 = u.valToPos(t[Math.min(k, t.length - 1)], 'x', true);
              ctx.fillRect(x0, u.bbox.top, Math.max(x1 - x0, 1), u.bbox.height);
              start = -1;
            }
          }
          ctx.restore();
        }],
      },
    };
  }

  // yInclude: a value the y range must show (the force threshold).
  function plot(parent, title, unit, series, extraPlugins, height, yInclude) {
    const box = document.createElement('div');
    box.className = 'plot';
    const heading = document.createElement('div');
    heading.className = 'plot-title';
    heading.textContent = title;
    box.appendChild(heading);
    parent.appendChild(box);
    const opts = {
      width: Math.max(480, parent.clientWidth || 900),
      height: height || 240,
      cursor: { sync: { key: sync.key } },
      scales: {
        x: { time: false },
        y: yInclude == null ? {} : {
          range: (u, lo, hi) => [Math.min(0, lo), Math.max(hi, 1.15 * yInclude)],
        },
      },
      axes: [{ label: 't [s]' }, { label: unit, size: 60 }],
      series: [{ label: 't [s]', value: (u, v) => v == null ? '' : v.toFixed(3) }].concat(series.map(
        (s, i) => ({ label: s.label, stroke: s.color || colors[i % colors.length], width: 1.25,
                     dash: s.dash, value: (u, v) => v == null ? '' : v.toPrecision(4) }))),
      plugins: extraPlugins || [],
    };
    const u = new uPlot(opts, [t].concat(series.map(s => s.values)), box);
    sync.sub(u);
    plots.push({ u, parent });
    return u;
  }

  const m = meta.metrics;
  const planned = meta.planned_marks.map(p => ({ t_s: p.t_s, label: p.name, color: '#888', dash: true }));
  const stops = [];
  for (const s of m.stop_points) {
    stops.push({ t_s: s.planned_s, label: s.name + ' planned', color: '#888', dash: true });
    stops.push({ t_s: s.reached_s, label: s.name + ' reached', color: '#17702a', dash: false, row: 2 });
  }
  if (m.execution_time_s >= 0)
    stops.push({ t_s: m.execution_time_s, label: 'done', color: '#17702a', row: 3 });
  const contactBand = band(data.contact_mode, 'rgba(255, 140, 0, 0.18)');
  const touchBand = band(data.in_contact, 'rgba(120, 120, 120, 0.12)');

  const jointBox = document.getElementById('joint-errors');
  for (let i = 0; i < dof; ++i)
    plot(jointBox, 'joint ' + (i + 1), 'mrad',
         [{ label: 'e' + (i + 1) + ' [mrad]', values: data.joint_error_mrad[i], color: colors[i] }],
         [marks(planned)], 170);

  plot(document.getElementById('cartesian-error'), 'tool point', 'mm',
       [{ label: '|x_d - x| [mm]', values: data.cartesian_error_mm }], [marks(stops)]);

  const torqueBox = document.getElementById('torques');
  for (let i = 0; i < dof; ++i)
    plot(torqueBox, 'joint ' + (i + 1) + ' (orange: contact mode)', 'Nm', [
      { label: 'tau_m (applied)', values: data.tau_m_Nm[i], color: '#1f77b4' },
      { label: 'tau_c (control)', values: data.tau_c_Nm[i], color: '#9467bd', dash: [4, 3] },
      { label: 'tau_el_hat', values: data.tau_el_hat_Nm[i], color: '#2ca02c' },
      { label: 'tau_el (true)', values: data.tau_el_true_Nm[i], color: '#8c564b', dash: [2, 2] },
      { label: 'tau_ext_hat', values: data.tau_ext_hat_Nm[i], color: '#d62728' },
    ], [contactBand], 200);

  const forceLevels = [{ y: meta.threshold_N, label: 'threshold ' + meta.threshold_N + ' N', color: '#b3141b' }];
  if (meta.release_N > 0)
    forceLevels.push({ y: meta.release_N, label: 'release ' + meta.release_N + ' N', color: '#b3141b', dash: true });
  plot(document.getElementById('contact-force'),
       meta.contact_mode_enabled ? 'orange: contact mode, grey: true contact'
                                 : 'contact mode off in this run; grey: true contact',
       'N', [
         { label: '|F_ext_hat| [N]', values: data.f_ext_hat_N, color: '#d62728' },
         { label: '|F_contact| true [N]', values: data.f_contact_N, color: '#1f77b4' },
       ], [touchBand, contactBand, levels(forceLevels)], 280, meta.threshold_N);

  // Each phantom's force against its ISO/TS 15066 limits, with its contact events.
  const phantomBox = document.getElementById('phantom-force');
  if (phantomBox && data.phantoms) {
    data.phantoms.forEach((p, i) => {
      const s = (m.safety || [])[i] || {};
      const events = [];
      if (s.contact && s.first_impact)
        events.push({ t_s: s.first_impact.start_s, label: 'first impact', color: '#b3141b' });
      (s.recontacts || []).forEach((r, j) =>
        events.push({ t_s: r.start_s, label: j === s.worst_recontact ? 'worst re-contact' : '',
                      color: '#ff7f0e', dash: true, row: 2 }));
      const limits = [{ y: p.transient_limit_N, label: 'transient limit ' + p.transient_limit_N + ' N',
                        color: '#b3141b' }];
      if (p.clamped)
        limits.push({ y: p.quasi_static_limit_N, label: 'quasi-static limit ' + p.quasi_static_limit_N + ' N',
                      color: '#b3141b', dash: true });
      plot(phantomBox, p.name + ' (' + p.region + (p.clamped ? ', clamped' : ', free') + ')', 'N',
           [{ label: 'force on ' + p.name + ' [N]', values: p.force_N, color: '#1f77b4' }],
           [marks(events), levels(limits)], 240, p.transient_limit_N);
    });
  }
  const rateBox = document.getElementById('time-rate');
  if (rateBox)
    plot(rateBox, 'speed limit', 'rate', [{ label: 'time rate', values: data.time_rate, color: '#2ca02c' }],
         [marks(stops)], 160);

  window.addEventListener('resize', () => {
    for (const p of plots) p.u.setSize({ width: Math.max(480, p.parent.clientWidth), height: p.u.height });
  });
})();

/* rapidgen's report page: draws the data of <script id="report-data"> with plotly.js.
   Units on the page: mm, deg, deg/s, mm/s, um; U in m^3. Nothing is loaded from anywhere. */
(function () {
  'use strict';
  var D = JSON.parse(document.getElementById('report-data').textContent);
  var COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2',
    '#17becf', '#bcbd22', '#7f7f7f'];
  var LIMIT_COLORS = ['#2ca02c', '#1f77b4', '#ff7f0e', '#d62728', '#9467bd', '#8c564b',
    '#e377c2', '#111111'];
  var CONFIG = {displaylogo: false, responsive: true};
  var state = {run: 0, colour: 'ratio', k: 0, timer: null};
  var api = {D: D, state: state, ready: false, errors: []};
  window.rapidgenReport = api;

  var slider = document.getElementById('time-slider');
  var runSelect = document.getElementById('run-select');
  var colourSelect = document.getElementById('colour-select');
  var view = document.getElementById('view3d');
  var PLOTS = ['plot-u', 'plot-ratio', 'plot-qdn', 'plot-axes', 'plot-speed'];

  function color(i) { return COLORS[i % COLORS.length]; }
  function run() { return D.runs[state.run]; }
  function fmt(v, d) { return (v === null || v === undefined) ? 'n/a' : Number(v).toFixed(d); }

  // ------------------------------------------------------------------ 3D view
  var T = {};
  function armXYZ(r, k) {
    var n = D.points.length, base = k * n * 3, a = r.arm;
    var x = [], y = [], z = [];
    for (var p = 0; p < n; p++) { x.push(a[base + 3 * p]); y.push(a[base + 3 * p + 1]); z.push(a[base + 3 * p + 2]); }
    return {x: x, y: y, z: z};
  }
  // The spray cone: apex at the nozzle, base circle of the gun's radius around the TCP.
  var CONE_N = 24;
  function coneXYZ(nz, tcp) {
    var ax = [tcp[0] - nz[0], tcp[1] - nz[1], tcp[2] - nz[2]];
    var L = Math.hypot(ax[0], ax[1], ax[2]) || 1;
    var w = [ax[0] / L, ax[1] / L, ax[2] / L];
    var h = Math.abs(w[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
    var u = [w[1] * h[2] - w[2] * h[1], w[2] * h[0] - w[0] * h[2], w[0] * h[1] - w[1] * h[0]];
    var lu = Math.hypot(u[0], u[1], u[2]); u = [u[0] / lu, u[1] / lu, u[2] / lu];
    var v = [w[1] * u[2] - w[2] * u[1], w[2] * u[0] - w[0] * u[2], w[0] * u[1] - w[1] * u[0]];
    var R = D.gun.radius, x = [nz[0]], y = [nz[1]], z = [nz[2]];
    for (var i = 0; i < CONE_N; i++) {
      var a = 2 * Math.PI * i / CONE_N, c = Math.cos(a) * R, s = Math.sin(a) * R;
      x.push(tcp[0] + c * u[0] + s * v[0]); y.push(tcp[1] + c * u[1] + s * v[1]);
      z.push(tcp[2] + c * u[2] + s * v[2]);
    }
    return {x: x, y: y, z: z};
  }
  var coneI = [], coneJ = [], coneK = [];
  for (var ci = 0; ci < CONE_N; ci++) { coneI.push(0); coneJ.push(1 + ci); coneK.push(1 + (ci + 1) % CONE_N); }

  // One ratio scale for every strategy: 0.5..1 widened to the 1st and 99th percentiles.
  var RATIO_RANGE = (function () {
    var all = [];
    D.runs.forEach(function (r) { r.ratio.forEach(function (v) { if (v !== null) all.push(v); }); });
    all.sort(function (a, b) { return a - b; });
    if (!all.length) return [0.5, 1.0];
    var lo = all[Math.floor(0.01 * (all.length - 1))], hi = all[Math.ceil(0.99 * (all.length - 1))];
    return [Math.min(0.5, lo), Math.max(1.0, hi)];
  })();
  function colouring(r) {
    var m = state.colour;
    if (m === 'speed') {
      return {v: r.speed, title: 'TCP speed (mm/s)', scale: 'Viridis', cmin: 0,
        cmax: D.programmed_speed || Math.max.apply(null, r.speed.filter(isFinite).concat([1]))};
    }
    if (m === 'limit') {
      var n = D.limits.length, scale = [], vals = r.limit.map(function (c) { return c < 0 ? null : c; });
      for (var i = 0; i < n; i++) { scale.push([i / n, LIMIT_COLORS[i]]); scale.push([(i + 1) / n, LIMIT_COLORS[i]]); }
      return {v: vals, title: 'limit holding the speed', scale: scale, cmin: -0.5, cmax: n - 0.5,
        ticks: {tickvals: D.limits.map(function (_, i) { return i; }), ticktext: D.limits}};
    }
    if (m === 'U') {
      var f = r.U.filter(function (u) { return u !== null; });
      return {v: r.U, title: 'U (m³)', scale: 'Viridis', cmin: Math.min.apply(null, f.concat([0])),
        cmax: Math.max.apply(null, f.concat([1e-9]))};
    }
    return {v: r.ratio, title: 'U / U(reference)', cmin: RATIO_RANGE[0], cmax: RATIO_RANGE[1],
      scale: [[0, '#a50026'], [0.25, '#f46d43'], [0.5, '#fee08b'], [0.75, '#a6d96a'], [1, '#006837']]};
  }

  function pathTrace(r) {
    var c = colouring(r);
    var bar = {title: {text: c.title, side: 'right'}, len: 0.7, thickness: 14};
    if (c.ticks) { bar.tickvals = c.ticks.tickvals; bar.ticktext = c.ticks.ticktext; }
    return {type: 'scatter3d', mode: 'lines', name: 'TCP path: ' + r.label, x: r.x, y: r.y, z: r.z,
      line: {width: 7, color: c.v.map(function (v) { return v === null ? NaN : v; }),
        colorscale: c.scale, cmin: c.cmin, cmax: c.cmax, showscale: true, colorbar: bar},
      hovertemplate: '%{x:.0f}, %{y:.0f}, %{z:.0f} mm<extra></extra>'};
  }

  function markerTrace() {
    var x = [], y = [], z = [], sym = [], col = [], txt = [], cd = [];
    D.runs.forEach(function (r, i) {
      [['worst', 'diamond', 'worst U'], ['slowest', 'square', 'lowest TCP speed']].forEach(function (w) {
        var k = r[w[0]];
        if (k === null || r.x[k] === null) return;
        x.push(r.x[k]); y.push(r.y[k]); z.push(r.z[k]); sym.push(w[1]); col.push(color(i));
        txt.push(r.label + ': ' + w[2] + ' at t = ' + fmt(r.t[k], 3) + ' s (U ' + fmt(r.U[k], 5) +
          ', ' + fmt(r.speed[k], 0) + ' mm/s)');
        cd.push([i, k]);
      });
    });
    return {type: 'scatter3d', mode: 'markers', name: 'worst U / lowest speed', x: x, y: y, z: z,
      text: txt, customdata: cd, hovertemplate: '%{text}<extra></extra>',
      marker: {size: 6, symbol: sym, color: col, line: {color: '#000', width: 1}}};
  }

  // The arm (floor to flange) and the gun (flange to TCP) as one polyline with per-vertex
  // colours: one WebGL object less to build on the first draw.
  function frameTraces(r, k) {
    var p = armXYZ(r, k), n = D.points.length;
    var nz = [p.x[n - 2], p.y[n - 2], p.z[n - 2]], tcp = [p.x[n - 1], p.y[n - 1], p.z[n - 1]];
    return {arm: {x: p.x, y: p.y, z: p.z, text: D.points}, cone: coneXYZ(nz, tcp)};
  }
  var ARM_COLOURS = [];
  function armColours() {
    if (!ARM_COLOURS.length) {
      for (var i = 0; i < D.points.length; i++) ARM_COLOURS.push(i < D.flange ? '#e0a000' : '#555555');
    }
    return ARM_COLOURS;
  }

  function build3d() {
    var traces = [], r = run();
    if (D.part) {
      T.part = traces.length;
      traces.push({type: 'mesh3d', name: 'part', x: D.part.x, y: D.part.y, z: D.part.z,
        i: D.part.i, j: D.part.j, k: D.part.k, color: '#b8c4d0', opacity: 0.55,
        flatshading: true, hoverinfo: 'skip', showscale: false});
    }
    T.path = traces.length; traces.push(pathTrace(r));
    T.marks = traces.length; traces.push(markerTrace());
    var fr = frameTraces(r, state.k);
    T.arm = traces.length;
    traces.push({type: 'scatter3d', mode: 'lines+markers', name: 'arm and gun', x: fr.arm.x,
      y: fr.arm.y, z: fr.arm.z, text: fr.arm.text, hovertemplate: '%{text}<extra></extra>',
      line: {width: 12, color: armColours()}, marker: {size: 4, color: '#333'}});
    T.cone = traces.length;
    traces.push({type: 'mesh3d', name: 'spray cone', x: fr.cone.x, y: fr.cone.y, z: fr.cone.z,
      i: coneI, j: coneJ, k: coneK, color: '#ff7f0e', opacity: 0.35, hoverinfo: 'skip'});
    var layout = {margin: {l: 0, r: 0, t: 0, b: 0}, showlegend: false, uirevision: 'keep',
      scene: {aspectmode: 'data', xaxis: {title: {text: 'x (mm)'}}, yaxis: {title: {text: 'y (mm)'}},
        zaxis: {title: {text: 'z (mm)'}}, camera: {eye: {x: 1.5, y: -1.5, z: 0.8}}}};
    return Plotly.newPlot(view, traces, layout, CONFIG).then(function () {
      view.on('plotly_click', function (ev) {
        var pt = ev.points && ev.points[0];
        if (pt && pt.curveNumber === T.marks && pt.customdata) jump(pt.customdata[0], pt.customdata[1]);
      });
    });
  }

  function updateFrame() {
    var fr = frameTraces(run(), state.k);
    return Plotly.restyle(view, {x: [fr.arm.x, fr.cone.x], y: [fr.arm.y, fr.cone.y],
      z: [fr.arm.z, fr.cone.z]}, [T.arm, T.cone]);
  }

  // ------------------------------------------------------------------ time plots
  function linesOf(key, scale, extra) {
    return D.runs.map(function (r, i) {
      return {type: 'scatter', mode: 'lines', name: r.label, x: r.t,
        y: r[key].map(function (v) { return v === null ? NaN : v * (scale || 1); }),
        line: {color: color(i), width: i === state.run ? 2.6 : 1.2}, hovertemplate: '%{y:.4g}'};
    }).concat(extra || []);
  }
  function cursor() {
    var t = run().t[state.k];
    return [{type: 'line', xref: 'x', yref: 'paper', x0: t, x1: t, y0: 0, y1: 1,
      line: {color: '#000', width: 1, dash: 'dot'}}];
  }
  function layout2d(title, ytitle) {
    // Left-aligned below the tool icons' row: centred, a long title ran under the icons
    // (Plotly puts them at the top right of the plot).
    return {title: {text: title, font: {size: 14}, x: 0, xref: 'paper', xanchor: 'left',
      y: 1, yref: 'paper', yanchor: 'bottom', pad: {b: 6}},
      margin: {l: 60, r: 10, t: 60, b: 40},
      xaxis: {title: {text: 't (s)'}}, yaxis: {title: {text: ytitle}}, shapes: cursor(),
      legend: {orientation: 'h', y: -0.32, yanchor: 'top'}, hovermode: 'x'};
  }
  function axesTraces() {
    var r = run();
    var tr = r.qd.map(function (qd, a) {
      var lim = D.robot.qd_max[a];
      return {type: 'scatter', mode: 'lines', name: 'axis ' + (a + 1), x: r.t,
        y: qd.map(function (v) { return v === null ? NaN : 100 * Math.abs(v) / lim; }),
        line: {color: LIMIT_COLORS[a + 1], width: 1.5}, hovertemplate: '%{y:.1f} %'};
    });
    tr.push({type: 'scatter', mode: 'lines', name: 'limit', x: [r.t[0], r.t[r.t.length - 1]],
      y: [100, 100], line: {color: '#000', dash: 'dash', width: 1}, hoverinfo: 'skip'});
    return tr;
  }
  function speedExtra() {
    if (!D.programmed_speed) return [];
    var t0 = Infinity, t1 = -Infinity;
    D.runs.forEach(function (r) { t0 = Math.min(t0, r.t[0]); t1 = Math.max(t1, r.t[r.t.length - 1]); });
    return [{type: 'scatter', mode: 'lines', name: 'programmed', x: [t0, t1],
      y: [D.programmed_speed, D.programmed_speed], line: {color: '#000', dash: 'dash', width: 1},
      hoverinfo: 'skip'}];
  }
  function anySpeed() {
    return D.runs.some(function (r) { return r.speed.some(function (v) { return v !== null; }); });
  }
  function plotSpecs() {
    return [
      ['plot-u', linesOf('U'), layout2d('Manipulability U', 'U (m³)')],
      ['plot-ratio', linesOf('ratio'), layout2d('U / U(reference)', 'ratio')],
      ['plot-qdn', linesOf('qdn'), layout2d('Joint speed norm ||q̇||', 'deg/s')],
      ['plot-axes', axesTraces(), layout2d('Every axis against its speed limit: ' + run().label, '% of the axis speed')],
      ['plot-speed', linesOf('speed', 1, speedExtra()), layout2d(anySpeed() ? 'TCP speed on the controller'
        : 'TCP speed on the controller: no program ran (see the strategy notes)', 'mm/s')]
    ];
  }
  function build2d() {
    // One plot per task: the 3D view and the slider answer between them.
    return plotSpecs().reduce(function (chain, s) {
      return chain.then(function () {
        return new Promise(function (done) { setTimeout(done, 0); });
      }).then(function () {
        var el = document.getElementById(s[0]);
        return Plotly.newPlot(el, s[1], s[2], CONFIG).then(function () {
          el.on('plotly_click', function (ev) {
            var pt = ev.points && ev.points[0];
            if (pt) setTime(nearestIndex(run().t, pt.x));
          });
        });
      });
    }, Promise.resolve());
  }
  function drawn(id) { var el = document.getElementById(id); return !!(el && el.data); }
  function nearestIndex(t, x) {
    var best = 0;
    for (var i = 1; i < t.length; i++) if (Math.abs(t[i] - x) < Math.abs(t[best] - x)) best = i;
    return best;
  }
  function moveCursors() {
    var t = run().t[state.k];
    return Promise.all(PLOTS.filter(drawn).map(function (id) {
      return Plotly.relayout(id, {'shapes[0].x0': t, 'shapes[0].x1': t});
    }));
  }

  // ------------------------------------------------------------------ film maps
  var VIRIDIS = [[68, 1, 84], [72, 40, 120], [62, 74, 137], [49, 104, 142], [38, 130, 142],
    [31, 158, 137], [53, 183, 121], [109, 205, 89], [180, 222, 44], [253, 231, 37]];
  function viridis(f) {
    f = Math.max(0, Math.min(1, f)) * (VIRIDIS.length - 1);
    var i = Math.min(VIRIDIS.length - 2, Math.floor(f)), w = f - i, a = VIRIDIS[i], b = VIRIDIS[i + 1];
    return [a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])];
  }
  function buildFilm() {
    var F = D.film, box = document.getElementById('film-maps');
    if (!F || !box) return;
    var px = Math.max(1, Math.floor(300 / F.nx));
    F.maps.forEach(function (m) {
      var fig = document.createElement('figure'), cv = document.createElement('canvas');
      cv.width = F.nx * px; cv.height = F.ny * px; cv.className = 'film-map';
      var g = cv.getContext('2d'), img = g.createImageData(cv.width, cv.height);
      for (var iy = 0; iy < F.ny; iy++) {
        for (var ix = 0; ix < F.nx; ix++) {
          var v = m.film[iy * F.nx + ix];
          var rgb = v === null ? [255, 255, 255] : viridis((v - F.vmin) / (F.vmax - F.vmin));
          for (var dy = 0; dy < px; dy++) {
            for (var dx = 0; dx < px; dx++) {
              // v grows upwards on the map, rows of the image downwards.
              var o = (((F.ny - 1 - iy) * px + dy) * cv.width + ix * px + dx) * 4;
              img.data[o] = rgb[0]; img.data[o + 1] = rgb[1]; img.data[o + 2] = rgb[2]; img.data[o + 3] = 255;
            }
          }
        }
      }
      g.putImageData(img, 0, 0);
      var cap = document.createElement('figcaption'), small = document.createElement('small');
      cap.textContent = m.label; small.textContent = m.caption;
      cap.appendChild(document.createElement('br')); cap.appendChild(small);
      fig.appendChild(cv); fig.appendChild(cap); box.appendChild(fig);
    });
    var sc = document.getElementById('film-scale'), g2 = sc.getContext('2d');
    var W = sc.width - 40;
    for (var x = 0; x < W; x++) {
      var c = viridis(x / (W - 1));
      g2.fillStyle = 'rgb(' + c.map(Math.round).join(',') + ')'; g2.fillRect(20 + x, 0, 1, 22);
    }
    g2.fillStyle = '#000'; g2.font = '12px sans-serif';
    g2.fillText(fmt(F.vmin, 1) + ' um', 20, 38);
    g2.fillText(fmt(F.vmax, 1) + ' um', W - 30, 38);
  }

  // ------------------------------------------------------------------ optimize sections
  // Equal scales on the three axes, none thinner than a quarter of the widest: a flat path
  // (all at one height) stays a path in a box, not a line in a sliver.
  function sceneBox(traces) {
    var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    traces.forEach(function (t) {
      ['x', 'y', 'z'].forEach(function (c, a) {
        (t[c] || []).forEach(function (v) {
          if (v !== null && isFinite(v)) { lo[a] = Math.min(lo[a], v); hi[a] = Math.max(hi[a], v); }
        });
      });
    });
    if (!(hi[0] >= lo[0])) return {aspectmode: 'data'};
    var span = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1), box = {aspectmode: 'manual'};
    var ratio = {};
    ['x', 'y', 'z'].forEach(function (c, a) {
      var w = Math.max(hi[a] - lo[a], 0.25 * span), mid = 0.5 * (lo[a] + hi[a]);
      box[c + 'axis'] = {range: [mid - 0.55 * w, mid + 0.55 * w], title: {text: c + ' (mm)'}};
      ratio[c] = w / span;
    });
    box.aspectratio = ratio;
    box.camera = {eye: {x: 1.0, y: -1.0, z: 0.6}};
    return box;
  }
  function buildPrograms() {
    return Promise.all((D.programs || []).map(function (p, i) {
      var el = document.getElementById('prog-' + i + '-3d');
      if (!el) return null;
      var traces = [];
      if (D.part) traces.push({type: 'mesh3d', x: D.part.x, y: D.part.y, z: D.part.z, i: D.part.i,
        j: D.part.j, k: D.part.k, color: '#b8c4d0', opacity: 0.5, hoverinfo: 'skip'});
      // The TCP runs the same path before and after (only the rotation about the spray axis
      // changes): the wide line under the narrow one shows where they part.
      [[p.before, 'as programmed', '#9ecae1', 10], [p.after, 'optimized', '#d62728', 4]].forEach(function (w) {
        if (w[0] === null) return;
        var r = D.runs[w[0]];
        traces.push({type: 'scatter3d', mode: 'lines', name: w[1], x: r.x, y: r.y, z: r.z,
          line: {width: w[3], color: w[2]}});
      });
      var t = p.targets.filter(function (q) { return q.x !== null; });
      traces.push({type: 'scatter3d', mode: 'markers', name: 'painting targets',
        x: t.map(function (q) { return q.x; }), y: t.map(function (q) { return q.y; }),
        z: t.map(function (q) { return q.z; }),
        text: t.map(function (q) { return q.name + ': ' + (q.kept ? 'kept (' + q.reason + ')' : 'changed') +
          ', U ' + fmt(q.u_old, 5) + ' -> ' + fmt(q.u_new, 5); }),
        hovertemplate: '%{text}<extra></extra>',
        marker: {size: 5, color: t.map(function (q) { return q.kept ? '#888' : '#d62728'; })}});
      return Plotly.newPlot(el, traces, {margin: {l: 0, r: 0, t: 0, b: 0},
        scene: sceneBox(traces), legend: {x: 0, y: 1}}, CONFIG);
    }));
  }

  // ------------------------------------------------------------------ state changes
  function readout() {
    var r = run(), k = state.k;
    document.getElementById('time-readout').textContent = 't = ' + fmt(r.t[k], 3) + ' s';
    var rows = [['strategy', r.label], ['t (s)', fmt(r.t[k], 3)], ['U (m³)', fmt(r.U[k], 5)],
      ['U / U(ref)', fmt(r.ratio[k], 3)], ['TCP speed (mm/s)', fmt(r.speed[k], 0)],
      ['limit', r.limit[k] < 0 ? 'n/a' : D.limits[r.limit[k]]], ['||q̇|| (deg/s)', fmt(r.qdn[k], 1)]];
    for (var a = 0; a < 6; a++) rows.push(['axis ' + (a + 1) + ' (deg)', fmt(r.q[a][k], 2)]);
    var el = document.getElementById('readout');
    el.textContent = '';
    var tb = document.createElement('table');
    rows.forEach(function (row) {
      var tr = document.createElement('tr'), th = document.createElement('th'), td = document.createElement('td');
      th.textContent = row[0]; td.textContent = row[1]; tr.appendChild(th); tr.appendChild(td); tb.appendChild(tr);
    });
    el.appendChild(tb);
  }
  function setTime(k) {
    var r = run();
    state.k = Math.max(0, Math.min(r.t.length - 1, k | 0));
    slider.value = String(state.k);
    readout();
    return Promise.all([updateFrame(), moveCursors()]);
  }
  function setRun(i) {
    var t = run().t[state.k];
    state.run = i;
    runSelect.value = String(i);
    var r = run();
    slider.max = String(r.t.length - 1);
    state.k = nearestIndex(r.t, t);
    document.getElementById('run-note').textContent = r.note;
    var done = [Plotly.restyle(view, pathUpdate(r), [T.path])];
    PLOTS.filter(drawn).forEach(function (id) {
      if (id === 'plot-axes') {
        done.push(Plotly.react(id, axesTraces(), layout2d('Every axis against its speed limit: ' + r.label,
          '% of the axis speed'), CONFIG));
      } else {
        done.push(Plotly.restyle(id, {'line.width': D.runs.map(function (_, j) { return j === i ? 2.6 : 1.2; })},
          D.runs.map(function (_, j) { return j; })));
      }
    });
    return Promise.all(done).then(function () { return setTime(state.k); });
  }
  function pathUpdate(r) {
    var p = pathTrace(r);
    return {x: [p.x], y: [p.y], z: [p.z], line: [p.line], name: [p.name]};
  }
  function setColour(m) {
    state.colour = m;
    colourSelect.value = m;
    return Plotly.restyle(view, pathUpdate(run()), [T.path]);
  }
  function jump(i, k) {
    var p = i === state.run ? Promise.resolve() : setRun(i);
    return p.then(function () { return setTime(k); });
  }
  function buildJumps() {
    var box = document.getElementById('jumps');
    D.runs.forEach(function (r, i) {
      [['worst', 'worst U'], ['slowest', 'lowest speed']].forEach(function (w) {
        var k = r[w[0]];
        if (k === null) return;
        var b = document.createElement('button');
        b.type = 'button'; b.className = 'jump'; b.style.borderColor = color(i);
        b.dataset.run = String(i); b.dataset.k = String(k); b.dataset.kind = w[0];
        b.textContent = r.label + ': ' + w[1] + ' (t = ' + fmt(r.t[k], 2) + ' s)';
        b.addEventListener('click', function () { jump(i, k); });
        box.appendChild(b);
      });
    });
  }
  function play() {
    var btn = document.getElementById('play');
    if (state.timer !== null) {
      clearInterval(state.timer); state.timer = null; btn.textContent = '\u25B6 play'; return;
    }
    btn.textContent = '\u275A\u275A pause';
    var busy = false;
    state.timer = setInterval(function () {
      if (busy) return;
      var n = run().t.length, step = Math.max(1, Math.round(n / 150));
      busy = true;
      setTime(state.k + step >= n ? 0 : state.k + step).then(function () { busy = false; });
    }, 60);
  }

  // ------------------------------------------------------------------ start
  api.setRun = setRun; api.setColour = setColour; api.setTime = setTime; api.jump = jump;
  api.pathColours = function () { return view.data[T.path].line.color; };
  api.armTrace = function () { var a = view.data[T.arm]; return [a.x, a.y, a.z]; };
  slider.max = String(run().t.length - 1);
  slider.addEventListener('input', function () { setTime(parseInt(slider.value, 10)); });
  runSelect.addEventListener('change', function () { setRun(parseInt(runSelect.value, 10)); });
  colourSelect.addEventListener('change', function () { setColour(colourSelect.value); });
  document.getElementById('play').addEventListener('click', play);
  document.getElementById('run-note').textContent = run().note;
  buildJumps();
  buildFilm();
  readout();
  api.marks = {start: performance.now()};
  build3d().then(function () {
    api.marks.view3d = performance.now();
    api.interactive = true;
    return build2d();
  }).then(buildPrograms).then(function () {
    api.ready = true;
    api.readyAt = performance.now();
    document.body.dataset.ready = '1';
  }).catch(function (e) {
    api.errors.push(String(e));
    throw e;
  });
})();

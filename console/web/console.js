// telemanip console: connects to the station's WebSocket (and, with ?also=HOST:PORT, to the
// other station's), keeps the last 20 s of frames and draws them with the 2-D canvas (no
// library: the traces, heat maps and finger drawing are a few lines each, and the page then
// needs no build step and no download). Read-only: it never sends anything but the WebSocket
// handshake.
//
// window.tmConsole exposes what the page shows, for the browser tests: the newest frame per
// side, the values last put on screen, and the snapshot-to-screen latencies (the station's
// stamp against performance.timeOrigin + performance.now(), CLOCK_REALTIME on both ends).
"use strict";
(() => {
  const WINDOW_S = 20;
  const CAUSE = { none: "", reach: "joint limits / IK (reach)", friction_cone: "friction cone", no_contact: "no contact", slip: "slip (friction learned)", hand_fault: "hand fault (nothing moves)" };
  const state = {
    hello: {}, last: {}, shown: {}, history: { local: [], remote: [] },
    latencies_ms: [], pending: [], messages: 0, draws: { traces: 0, pads: 0, fingers: 0 }, connected: {},
  };
  window.tmConsole = state;

  const $ = (id) => document.getElementById(id);
  const fmt = (v, digits) => (v === null || v === undefined || Number.isNaN(v) ? "-" : Number(v).toFixed(digits));
  const nowUnixMs = () => performance.timeOrigin + performance.now();

  // ---- connections ------------------------------------------------------------------------
  function connect(url, label) {
    const ws = new WebSocket(url);
    ws.onopen = () => { state.connected[label] = true; showConnections(); };
    ws.onclose = () => { state.connected[label] = false; showConnections(); setTimeout(() => connect(url, label), 1000); };
    ws.onmessage = (ev) => {
      const parsed = JSON.parse(ev.data);  // one message, or an array of them (the runner: both sides)
      for (const msg of Array.isArray(parsed) ? parsed : [parsed]) take(msg);
    };
  }
  function take(msg) {
      state.messages++;
      if (msg.type === "hello") {
        state.hello[msg.side] = msg;
        $(msg.side).hidden = false;
        return;
      }
      state.last[msg.side] = msg;
      const h = state.history[msg.side];
      h.push(msg);
      while (h.length && h[h.length - 1].t_s - h[0].t_s > WINDOW_S) h.shift();
      if (h.length > 1 && msg.t_s < h[h.length - 2].t_s) h.splice(0, h.length - 1);  // the station restarted
      state.pending.push(msg);
      if (state.pending.length === 1) requestAnimationFrame(draw);
  }
  function showConnections() {
    $("connections").textContent = Object.entries(state.connected).map(([k, v]) => `${k}: ${v ? "connected" : "reconnecting"}`).join("  ");
  }
  const params = new URLSearchParams(location.search);
  const scheme = location.protocol === "https:" ? "wss://" : "ws://";
  connect(`${scheme}${location.host}/ws${location.search}`, location.host);
  if (params.get("also")) {
    const token = params.get("also_token");
    connect(`${scheme}${params.get("also")}/ws${token ? "?token=" + encodeURIComponent(token) : ""}`, params.get("also"));
  }

  // ---- drawing ----------------------------------------------------------------------------
  function draw() {
    const drawnAt = nowUnixMs();
    const sides = new Set();
    for (const m of state.pending) {
      state.latencies_ms.push(drawnAt - m.stamp_unix_ms);
      sides.add(m.side);
    }
    state.pending = [];
    if (state.latencies_ms.length > 20000) state.latencies_ms.splice(0, 10000);
    if (sides.has("local")) drawLocal(state.last.local);
    if (sides.has("remote")) drawRemote(state.last.remote);
  }

  function setText(id, text, alarm) {
    const el = $(id);
    el.textContent = text;
    if (alarm !== undefined) el.classList.toggle("alarm", !!alarm);
  }

  function counters(id, accepted, acceptedLabel, rejected) {
    const rows = [[acceptedLabel, accepted]].concat(Object.entries(rejected).map(([k, v]) => ["rejected: " + k, v]));
    $(id).innerHTML = rows.map(([k, v]) => `<tr><td>${k}</td><td>${v}</td></tr>`).join("");
  }

  function drawLocal(f) {
    const hello = state.hello.local || {};
    setText("local-link", f.link, f.link !== "OK");
    setText("local-grasp", f.grasp, f.grasp === "LOST");
    setText("local-watchdog", f.watchdog ? "no command" : "ok", f.watchdog);
    setText("local-hand", f.hand_fault ? "FAULT" : "ok", f.hand_fault);
    setText("local-device", f.device_fault ? "FAULT: " + f.device_fault_reason : "ok", !!f.device_fault);
    setText("local-b", f.b ? "1" : "0", f.b);
    setText("local-b_cause", f.b ? CAUSE[f.b_cause] || f.b_cause : "");
    setText("local-gamma_l", fmt(f.gamma_l_deg, 2));
    setText("local-gamma_r", fmt(f.gamma_r_deg, 2));
    setText("local-tau", fmt(f.tau_nm, 3));
    setText("local-rtt", fmt(f.round_trip_s, 3), f.round_trip_s > f.round_trip_bound_s);
    setText("local-margin", fmt(f.condition3_margin_s, 3), f.condition3_margin_s < 0);
    counters("local-counters", f.feedback_accepted, "accepted", f.rejected);
    state.shown.local = { t_s: f.t_s, clock_s: f.clock_s, gamma_l_deg: Number(fmt(f.gamma_l_deg, 2)), gamma_r_deg: Number(fmt(f.gamma_r_deg, 2)),
                          tau_nm: Number(fmt(f.tau_nm, 3)), b: f.b, b_cause: $("local-b_cause").textContent };
    const h = state.history.local;
    trace($("local-angles"), h, [{ key: "gamma_l_deg", color: "#1f77b4" }, { key: "gamma_r_deg", color: "#ff7f0e" }], { span: 2 });
    trace($("local-torque"), h, [{ key: "tau_nm", color: "#2ca02c" }], { span: 0.05 });
    trace($("local-delay"), h, [{ key: "round_trip_s", color: "#8e44ad" }],
          { lines: [{ y: hello.round_trip_bound_s, color: "#555", dash: [4, 3] }, { y: hello.condition3_round_trip_limit_s, color: "#c0392b" }],
            min: 0, noB: true });
    state.draws.traces++;
  }

  function drawRemote(f) {
    const hello = state.hello.remote || {};
    setText("remote-grasp", f.grasp + (f.dropped ? " (DROPPED)" : ""), f.grasp === "LOST" || f.dropped);
    setText("remote-watchdog", f.watchdog ? "no command" : "ok", f.watchdog);
    setText("remote-hand", f.hand_fault ? "FAULT: " + f.hand_fault : "ok", !!f.hand_fault);
    setText("remote-b", f.b ? "1" : "0", f.b);
    setText("remote-b_cause", f.b ? CAUSE[f.b_cause] || f.b_cause : "");
    setText("remote-gamma_l", fmt(f.gamma_l_deg, 2));
    setText("remote-gamma_r", fmt(f.gamma_r_deg, 2));
    setText("remote-gamma_true", fmt(f.gamma_true_deg, 2));
    setText("remote-f_k", fmt(f.f_k_n, 2), hello.f_d_n !== undefined && Math.abs(f.f_k_n - hello.f_d_n) > hello.force_band_n);
    setText("remote-beta", `${fmt(f.beta_deg[0], 1)}, ${fmt(f.beta_deg[1], 1)} / ${fmt(hello.alpha_deg, 1)}`);
    counters("remote-counters", f.commands_accepted, "accepted", f.rejected);
    state.shown.remote = { t_s: f.t_s, clock_s: f.clock_s, gamma_l_deg: Number(fmt(f.gamma_l_deg, 2)), gamma_r_deg: Number(fmt(f.gamma_r_deg, 2)),
                           gamma_true_deg: f.gamma_true_deg === null ? null : Number(fmt(f.gamma_true_deg, 2)),
                           f_k_n: Number(fmt(f.f_k_n, 2)), b: f.b, b_cause: $("remote-b_cause").textContent };
    const h = state.history.remote;
    trace($("remote-angles"), h, [{ key: "gamma_l_deg", color: "#1f77b4" }, { key: "gamma_r_deg", color: "#ff7f0e" },
                                  { key: "gamma_true_deg", color: "#000", dash: [5, 3] }], { span: 2 });
    const fd = hello.f_d_n, band = hello.force_band_n;
    trace($("remote-force"), h, [{ key: "f_k_n", color: "#2ca02c" }, { key: (m) => (m.f_true_n ? (m.f_true_n[0] + m.f_true_n[1]) / 2 : null), color: "#000", dash: [5, 3] }],
          { band: fd === undefined ? null : [fd - band, fd + band], lines: fd === undefined ? [] : [{ y: fd, color: "#888" }], min: 0, noB: true });
    state.draws.traces++;
    pads($("remote-pads"), f, hello);
    fingers($("remote-fingers"), f);
  }

  // A scrolling time trace of the history; B = 1 shaded unless opts.noB.
  function trace(canvas, history, series, opts) {
    const ctx = canvas.getContext("2d");
    const W = canvas.width, H = canvas.height, L = 44, R = 6, T = 6, B = 16;
    ctx.clearRect(0, 0, W, H);
    if (!history.length) return;
    const value = (s, m) => (typeof s.key === "function" ? s.key(m) : m[s.key]);
    const t1 = history[history.length - 1].t_s, t0 = t1 - WINDOW_S;
    let lo = Infinity, hi = -Infinity;
    for (const m of history) for (const s of series) { const v = value(s, m); if (v !== null && v !== undefined) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }
    for (const l of opts.lines || []) if (l.y !== undefined && l.y !== null) { lo = Math.min(lo, l.y); hi = Math.max(hi, l.y); }
    if (opts.band) { lo = Math.min(lo, opts.band[0]); hi = Math.max(hi, opts.band[1]); }
    if (opts.min !== undefined) lo = Math.min(lo, opts.min);
    const span = Math.max(hi - lo, opts.span || 1e-3);
    const mid = (hi + lo) / 2; lo = mid - span * 0.55; hi = mid + span * 0.55;
    const x = (t) => L + (W - L - R) * (t - t0) / WINDOW_S;
    const y = (v) => T + (H - T - B) * (1 - (v - lo) / (hi - lo));
    if (!opts.noB) {
      ctx.fillStyle = "rgba(192, 57, 43, 0.15)";
      for (let i = 1; i < history.length; i++) if (history[i].b) ctx.fillRect(x(history[i - 1].t_s), T, x(history[i].t_s) - x(history[i - 1].t_s) + 1, H - T - B);
    }
    if (opts.band) { ctx.fillStyle = "rgba(0, 0, 0, 0.07)"; ctx.fillRect(L, y(opts.band[1]), W - L - R, y(opts.band[0]) - y(opts.band[1])); }
    ctx.strokeStyle = "#ccc"; ctx.lineWidth = 1; ctx.setLineDash([]);
    ctx.strokeRect(L, T, W - L - R, H - T - B);
    ctx.fillStyle = "#444"; ctx.font = "10px monospace"; ctx.textAlign = "right";
    for (const v of [lo + 0.05 * (hi - lo), (lo + hi) / 2, hi - 0.05 * (hi - lo)]) ctx.fillText(v.toFixed(Math.abs(hi - lo) < 1 ? 3 : 1), L - 3, y(v) + 3);
    ctx.textAlign = "left"; ctx.fillText(`t = ${t1.toFixed(1)} s`, L + 2, H - 3);
    for (const l of opts.lines || []) {
      if (l.y === undefined || l.y === null) continue;
      ctx.strokeStyle = l.color; ctx.setLineDash(l.dash || []); ctx.beginPath(); ctx.moveTo(L, y(l.y)); ctx.lineTo(W - R, y(l.y)); ctx.stroke();
    }
    for (const s of series) {
      ctx.strokeStyle = s.color; ctx.lineWidth = 1.5; ctx.setLineDash(s.dash || []); ctx.beginPath();
      let pen = false;
      for (const m of history) {
        const v = value(s, m);
        if (v === null || v === undefined) { pen = false; continue; }
        if (pen) ctx.lineTo(x(m.t_s), y(v)); else { ctx.moveTo(x(m.t_s), y(v)); pen = true; }
      }
      ctx.stroke();
    }
    ctx.setLineDash([]);
  }

  // Both 68-texel pads as heat maps (w across, s along the pad, row 1 at the bottom).
  function pads(canvas, f, hello) {
    if (!hello.texels) return;
    const ctx = canvas.getContext("2d");
    const W = canvas.width, H = canvas.height, pitch = hello.texel_pitch_mm, max = hello.texel_max_raw;
    ctx.clearRect(0, 0, W, H);
    const scale = (H - 24) / (13 * pitch);
    for (let p = 0; p < 2; p++) {
      const ox = 20 + p * (W / 2), raw = f.pads[p];
      const cx = (w) => ox + (w + 3 * pitch) * scale, cy = (s) => H - 18 - s * scale;
      hello.texels.forEach(([row, col, s, w], i) => {
        const v = Math.min(1, raw[i] / max);
        ctx.fillStyle = heat(v);
        ctx.fillRect(cx(w - pitch / 2) + 0.5, cy(s + pitch / 2) + 0.5, pitch * scale - 1, pitch * scale - 1);
      });
      const c = f.contacts[p];
      if (c.valid) {
        const [s, w] = c.barycentre_mm, X = cx(w), Y = cy(s);
        ctx.strokeStyle = "#00a0ff"; ctx.lineWidth = 2; ctx.beginPath();
        ctx.moveTo(X - 6, Y); ctx.lineTo(X + 6, Y); ctx.moveTo(X, Y - 6); ctx.lineTo(X, Y + 6); ctx.stroke();
      }
      ctx.fillStyle = "#333"; ctx.font = "11px sans-serif";
      ctx.fillText(`${p === 0 ? "left" : "right"} ${fmt(c.force_n, 2)} N`, ox, H - 3);
    }
    state.draws.pads++;
  }
  function heat(v) {  // white -> yellow -> red -> dark red
    const r = 255, g = Math.round(255 * Math.max(0, 1 - 1.4 * v)), b = Math.round(255 * Math.max(0, 1 - 3 * v));
    const k = v > 0.7 ? 1 - (v - 0.7) : 1;
    return `rgb(${Math.round(r * k)}, ${Math.round(g * k)}, ${Math.round(b * k)})`;
  }

  // The two fingers in the pinch plane [mm], y up: links, pads, contacts, grasp line, cones.
  let view = null;
  function fingers(canvas, f) {
    const ctx = canvas.getContext("2d");
    const W = canvas.width, H = canvas.height;
    ctx.clearRect(0, 0, W, H);
    if (!view) {  // fixed once from the first frame, so the drawing does not jump
      const pts = f.fingers.flatMap((g) => g.links.concat(g.pad));
      const xs = pts.map((p) => p[0]), ys = pts.map((p) => p[1]);
      const span = Math.max(Math.max(...xs) - Math.min(...xs), Math.max(...ys) - Math.min(...ys)) * 1.25 + 20;
      view = { cx: (Math.max(...xs) + Math.min(...xs)) / 2, cy: (Math.max(...ys) + Math.min(...ys)) / 2, s: Math.min(W, H) / span };
    }
    const X = (p) => W / 2 + (p[0] - view.cx) * view.s, Y = (p) => H / 2 - (p[1] - view.cy) * view.s;
    const line = (pts, color, width, dash) => {
      ctx.strokeStyle = color; ctx.lineWidth = width; ctx.setLineDash(dash || []); ctx.beginPath();
      pts.forEach((p, i) => (i ? ctx.lineTo(X(p), Y(p)) : ctx.moveTo(X(p), Y(p)))); ctx.stroke();
    };
    for (const g of f.fingers) { line(g.links, "#888", 6); line(g.pad, "#1f77b4", 3); }
    if (f.grasp_line) line(f.grasp_line, "#555", 1, [4, 3]);
    for (const c of f.contacts) {
      if (!c.point_mm) continue;
      const p = c.point_mm, L = 22;
      for (const e of c.cone) line([p, [p[0] + L * e[0], p[1] + L * e[1]]], f.b && f.b_cause === "friction_cone" ? "#c0392b" : "#e67e22", 1.5);
      ctx.fillStyle = "#c0392b"; ctx.beginPath(); ctx.arc(X(p), Y(p), 3.5, 0, 2 * Math.PI); ctx.fill();
    }
    ctx.setLineDash([]);
    state.draws.fingers++;
  }
})();

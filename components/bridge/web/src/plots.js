// Live time-series plots on a canvas: a window of the last `span` seconds, auto-scaled, with
// optional horizontal bands (the singular regions: |factor / threshold| < 1).
const COLORS = ["#5fa8ff", "#ff8a5f", "#6fdc8c", "#f2d15c", "#c88bff", "#5fe0e0", "#ff6fa8", "#b0b0b0"];

export class Plot {
  // clamp: [lo, hi]: values outside are drawn at the edge (a measure that is only of interest near
  // its band).
  constructor(canvas, { span = 10, series = [], bands = [], min = null, max = null, clamp = null } = {}) {
    this.clamp = clamp;
    this.canvas = canvas;
    this.span = span;
    this.series = series.map((name, i) => ({ name, color: COLORS[i % COLORS.length], t: [], v: [] }));
    this.bands = bands; // [{lo, hi, color}]
    this.fixedMin = min;
    this.fixedMax = max;
    this.now = 0;
    this.dirty = true;
  }

  legend(element) {
    element.innerHTML = this.series.map((s) => `<span style="color:${s.color}">■ ${s.name}</span>`).join("");
  }

  clear() {
    for (const s of this.series) {
      s.t = [];
      s.v = [];
    }
    this.dirty = true;
  }

  // t: seconds (any origin, increasing); values: one per series (null: no point).
  add(t, values) {
    if (t < this.now - this.span) return;
    if (t < this.now) this.clear(); // time went back (a new run, a seek)
    this.now = t;
    values.forEach((v, i) => {
      const s = this.series[i];
      if (!s || v == null || !Number.isFinite(v)) return;
      if (this.clamp) v = Math.min(this.clamp[1], Math.max(this.clamp[0], v));
      // Keep about 2000 points per window (decimate a 1 kHz stream).
      if (s.t.length > 0 && t - s.t[s.t.length - 1] < this.span / 2000) return;
      s.t.push(t);
      s.v.push(v);
    });
    const from = t - this.span;
    for (const s of this.series) {
      let k = 0;
      while (k < s.t.length && s.t[k] < from) ++k;
      if (k > 0) {
        s.t.splice(0, k);
        s.v.splice(0, k);
      }
    }
    this.dirty = true;
  }

  draw() {
    if (!this.dirty) return;
    this.dirty = false;
    const c = this.canvas;
    const w = (c.width = c.clientWidth * (window.devicePixelRatio || 1));
    const h = (c.height = c.clientHeight * (window.devicePixelRatio || 1));
    const g = c.getContext("2d");
    g.clearRect(0, 0, w, h);
    let lo = Infinity, hi = -Infinity;
    for (const s of this.series) for (const v of s.v) (lo = Math.min(lo, v)), (hi = Math.max(hi, v));
    for (const b of this.bands) (lo = Math.min(lo, b.lo)), (hi = Math.max(hi, b.hi));
    if (this.fixedMin != null) lo = Math.min(lo, this.fixedMin);
    if (this.fixedMax != null) hi = Math.max(hi, this.fixedMax);
    if (!Number.isFinite(lo)) (lo = 0), (hi = 1);
    if (hi - lo < 1e-9) (lo -= 0.5), (hi += 0.5);
    const pad = (hi - lo) * 0.08;
    lo -= pad;
    hi += pad;
    const x = (t) => ((t - (this.now - this.span)) / this.span) * w;
    const y = (v) => h - ((v - lo) / (hi - lo)) * h;
    for (const b of this.bands) {
      g.fillStyle = b.color;
      g.fillRect(0, y(b.hi), w, y(b.lo) - y(b.hi));
    }
    g.strokeStyle = "#2c333d";
    g.beginPath();
    g.moveTo(0, y(0));
    g.lineTo(w, y(0));
    g.stroke();
    g.lineWidth = 1.5 * (window.devicePixelRatio || 1);
    for (const s of this.series) {
      if (s.t.length === 0) continue;
      g.strokeStyle = s.color;
      g.beginPath();
      s.t.forEach((t, i) => (i === 0 ? g.moveTo(x(t), y(s.v[i])) : g.lineTo(x(t), y(s.v[i]))));
      g.stroke();
    }
    g.fillStyle = "#8fa3b8";
    g.font = `${11 * (window.devicePixelRatio || 1)}px system-ui`;
    g.fillText(hi.toPrecision(3), 4, 12 * (window.devicePixelRatio || 1));
    g.fillText(lo.toPrecision(3), 4, h - 4);
  }
}

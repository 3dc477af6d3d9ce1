// Light and power (issue 16): the shadow bands behind every history, the power and state-of-charge figure.
// Numbers come from the result (lighting.eclipses, power.*); nothing is recomputed here.

const SHADOW_COLOR = "rgba(20, 24, 33, 0.22)";

/**
 * The eclipses as bands behind a history: one single-row heatmap (exact entry/exit edges, like the
 * controller-mode bands), grey where the spacecraft is in shadow (fraction ≥ ½), transparent elsewhere.
 */
export function shadowBandTraces(eclipses, tEnd, tscale, xaxis, yaxis, lo, hi) {
  const x = [], z = [];
  let last = null;
  for (const e of eclipses || []) {
    const a = e.entry_s * tscale, b = (e.exit_s ?? tEnd) * tscale;
    if (last === null || a > last) { if (last !== null) z.push(null); x.push(a); }
    x.push(b); z.push(1);
    last = b;
  }
  if (!z.length) return [];
  return [{
    type: "heatmap", x, y: [lo, hi], z: [z], zmin: 0, zmax: 1, colorscale: [[0, SHADOW_COLOR], [1, SHADOW_COLOR]],
    showscale: false, hoverinfo: "skip", xaxis, yaxis, name: "shadow", showlegend: false, zsmooth: false,
  }];
}

/** Where the shadow bands come from: the figure options carry the eclipses with the controller modes. */
export function withEclipses(modes, result) {
  const t = result.t_s || [];
  modes.eclipses = result.lighting?.eclipses || [];
  modes.tEnd = t.length ? t[t.length - 1] : 0;
  return modes;
}

/** The power figure of a solar-electric run: arrays, thrusters (available, used), Isp and state of charge. */
export function powerFigures(r, tAxis, modes, historyGrid, fmt) {
  const p = r.power;
  if (!p?.t_s?.length) return [];
  const kW = (a) => a.map((v) => v / 1000);
  const panels = [{
    title: "power [kW]", traces: [
      { y: kW(p.array_power_W), name: `arrays (${p.pointing})`, color: "#e08e0b", legend: true },
      { y: kW(p.thruster_power_available_W), name: "available to the thrusters", color: "#1f5fa8", legend: true },
      { y: kW(p.thruster_power_used_W), name: "used by the thrusters", color: "#d1495b", legend: true },
    ],
  }];
  if (p.isp_follows_power) panels.push({ title: "Isp [s]", traces: [{ y: p.isp_s, name: "Isp at the operating point", color: "#6a4c93", legend: true }] });
  if (p.soc?.length) {
    const b = p.battery;
    panels.push({ title: "state of charge [–]", range: [-0.02, 1.02], traces: [
      { y: p.soc, name: "battery state of charge", color: "#2e8b57", legend: true },
      { y: p.soc.map(() => b.soc_min), name: `reserve for the bus ${fmt(100 * b.soc_min, 3)} %`, color: "#333", dash: "dash", legend: true },
    ] });
  }
  const eb = p.energy_balance;
  const note = [`eclipse fraction ${fmt(100 * (p.eclipse_fraction || 0), 3)} %`, `bus ${fmt(p.bus_load_W, 4)} W`,
    eb ? `battery: stored ${fmt(eb.stored_Wh / 1000, 4)} kWh, delivered ${fmt(eb.delivered_Wh / 1000, 4)} kWh, lowest ${fmt(100 * eb.soc_min_reached, 3)} %` : "no battery"].join("; ");
  return [{
    id: "power", nav: "Power", title: "Power: the arrays, the thrusters and the battery", note: `${note}; bands: shadow`,
    build: () => historyGrid(p.t_s, tAxis, panels, { modes }),
  }];
}

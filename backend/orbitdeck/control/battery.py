"""The battery's state of charge along an arc's dense solution, and its energy balance.

Power balance at every dense sample (kW): net = P_arrays − P_bus − P_thrusters (the thrusters draw the power of
the operating point the law commands, ``control.power``). net > 0 charges the battery at η_c min(net, P_charge,max)
until it is full (the rest is shunted); net < 0 is taken from it at |net|/η_d. The rate is averaged over each
interval between samples (≤ 10 s apart: the trapezoid rule of the piecewise-smooth rate). The thrusters may draw
it only above ``soc_min`` (``reserve_reached_s`` gives where they reach it); the bus may use the reserve down to
empty (``empty_at_s``: the bus browns out).

Energy conserved by construction of the accounts: E_end − E_start = η_c × (drawn for charging) − (delivered)/η_d,
with the shunted surplus counted apart.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

WH_PER_KWS = 1.0 / 3.6     # 1 kW·s = 1/3.6 Wh


@dataclass
class BatteryTrack:
    t_s: np.ndarray
    energy_Wh: np.ndarray
    charge_drawn_Wh: float = 0.0      # from the arrays into the charger
    stored_Wh: float = 0.0            # … of which stored (η_c)
    delivered_Wh: float = 0.0         # to the bus and thrusters
    taken_Wh: float = 0.0             # … taken from storage (/η_d)
    shunted_Wh: float = 0.0           # surplus the full battery could not take
    unserved_Wh: float = 0.0          # load the empty battery could not give
    reserve_reached_s: float | None = None
    empty_at_s: float | None = None
    extra: dict = field(default_factory=dict)


def track(t: np.ndarray, net_kw: np.ndarray, from_battery: np.ndarray, e0_Wh: float, battery: dict) -> BatteryTrack:
    """Integrate the stored energy over samples t [s] of the net power [kW]; ``from_battery`` marks samples where
    the thrusters run on the battery (the reserve applies to them)."""
    cap = battery["capacity_Wh"]
    eta_c, eta_d = battery["charge_efficiency"], battery["discharge_efficiency"]
    cmax = battery.get("charge_power_max_W")
    cmax_kw = np.inf if cmax is None else cmax / 1000.0
    reserve = battery["soc_min"] * cap
    into = np.where(net_kw > 0.0, eta_c * np.minimum(net_kw, cmax_kw), net_kw / eta_d) * WH_PER_KWS  # Wh/s
    e = np.empty(len(t))
    e[0] = e0_Wh
    out = BatteryTrack(t, e)
    for k in range(len(t) - 1):
        dt = t[k + 1] - t[k]
        r = 0.5 * (into[k] + into[k + 1])          # into storage, averaged over the interval [Wh/s]
        ek, want = e[k], r * dt
        if want > 0.0:
            acc = min(want, max(cap - ek, 0.0))
            out.stored_Wh += acc
            out.charge_drawn_Wh += acc / eta_c
            out.shunted_Wh += (want - acc) / eta_c
            e[k + 1] = ek + acc
        elif want < 0.0:
            take = min(-want, max(ek, 0.0))
            out.taken_Wh += take
            out.delivered_Wh += take * eta_d
            out.unserved_Wh += (-want - take) * eta_d
            e[k + 1] = ek - take
            if out.empty_at_s is None and take < -want:
                out.empty_at_s = float(t[k] + take / -r)
            if out.reserve_reached_s is None and (from_battery[k] or from_battery[k + 1]) and ek > reserve >= e[k + 1]:
                out.reserve_reached_s = float(t[k] + (ek - reserve) / -r)
        else:
            e[k + 1] = ek
    return out


def merge(tracks: list[BatteryTrack]) -> dict:
    """The run's energy balance from its arcs' tracks [Wh]."""
    keys = ("charge_drawn_Wh", "stored_Wh", "delivered_Wh", "taken_Wh", "shunted_Wh", "unserved_Wh")
    out = {k: float(sum(getattr(tr, k) for tr in tracks)) for k in keys}
    if tracks:
        out["energy_start_Wh"] = float(tracks[0].energy_Wh[0])
        out["energy_end_Wh"] = float(tracks[-1].energy_Wh[-1])
        out["balance_error_Wh"] = out["energy_end_Wh"] - out["energy_start_Wh"] - (out["stored_Wh"] - out["taken_Wh"])
        empty = [tr.empty_at_s for tr in tracks if tr.empty_at_s is not None]
        out["empty_at_s"] = min(empty) if empty else None
    return out

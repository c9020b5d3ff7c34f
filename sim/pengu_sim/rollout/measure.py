"""Stage 4, measure: what a chunk's rollouts did, accumulated tick by tick and reduced to columns at the end.

``Meters`` keeps, over the metric window (gait start + warm-up .. end):

- online contact accumulators, every 1 ms substep (duty factor, support, flight
  runs), the simulated servo velocities, the slip and power meters;
- control-rate traces (planar COM/torso/feet, torso roll and pitch, the gait
  check's samples; index = tick - k_settle, entry j = the state after tick j);
- the firmware limiter's count at the window start and the torso goal's clamp.

``Meters.measured_columns`` reduces them to the measured columns (no success
rule: pengu_sim.rollout.decide). Definitions: pengu_sim.runner's module doc.

Blocks: what no stage reads before the end (the per-substep accumulators, the
contact trace and the trace samples) is kept, tick by tick, and computed for
``BLOCK`` ticks at once (``flush``; the reductions at the end flush first): the
per-tick cost of numpy's calls, not their size, is what a tick costs, and a
block of ticks is one call where a tick was one. Every value is the one a tick
by tick computation gives, bit for bit: the same elementwise arithmetic on the
same per-row shapes, and each accumulator added to tick after tick in order
(``np.add.at``). What the early stop reads every tick — the flight runs and the
heading — is computed every tick.
"""
from __future__ import annotations

import math

import numpy as np

from pengu_sim.configs import TOTAL_MASS_KG
from pengu_sim.gait_check import gait_check_metrics
from pengu_sim.metrics import analytic_vel_ok_frac, support_fractions, trace_metrics
from pengu_sim.trace import PlanarTrace

#: ticks whose substeps and trace samples are computed together (module doc)
BLOCK = 32


def _starts_at(a: np.ndarray, arena: np.ndarray, row: int) -> bool:
    """Whether a is arena's rows from row on (a record_buffer)."""
    return (a.base is arena and a.ndim == arena.ndim
            and a.__array_interface__["data"][0] == arena.__array_interface__["data"][0] + row * arena.strides[0])


class Meters:
    """The accumulators and traces of one built chunk (pengu_sim.rollout.build.Chunk)."""

    def __init__(self, chunk, mu: float, supply_v: float, record: bool) -> None:
        from pengu_sim.electrical import PowerMeter
        from pengu_sim.slip import SlipMeter

        model, lay, n = chunk.model, chunk.lay, chunk.n
        n_w, sub = chunk.sched.n_w, chunk.sched.sub
        self.chunk = chunk
        self.record = record
        self.vmax = math.radians(chunk.cr.vel_limit_deg_s)
        self.c_l = np.zeros(n); self.c_r = np.zeros(n); self.c_ds = np.zeros(n); self.c_ss = np.zeros(n)
        self.c_fl = np.zeros(n); self.c_tot = np.zeros(n)
        self.run = np.zeros(n, dtype=np.int64)       # present flight run (substeps) ...
        self.maxrun = np.zeros(n, dtype=np.int64)    # ... and the longest
        self.v_ok = np.zeros(n); self.v_tot = np.zeros(n)
        self.slipm = SlipMeter(model, lay, n, mu)            # stance travel at / inside the friction limit
        self.powm = PowerMeter(model, lay, n, supply_v)      # the servos' electrical energy
        self.clip0 = None
        self.torso_clamp = np.zeros(n)       # window ticks with the torso goal at its joint range clamp
        self.torso_lim = min(abs(chunk.lo[0]), abs(chunk.hi[0])) - 1e-4
        self.contact_tr = np.zeros((n, n_w * sub, 2), dtype=bool)   # every 1 ms substep of the rollout
        self.planar = PlanarTrace.zeros(n, n_w + 1)
        self.tr = self.planar.data
        self.roll_tr = np.zeros((n, n_w + 1), dtype=np.float32)
        self.pitch_tr = np.zeros((n, n_w + 1), dtype=np.float32)
        self.clear_tr = np.zeros((n, n_w + 1, 2))
        self.loop_tr = np.zeros((n, n_w + 1))
        self.share_tr = np.full((n, n_w + 1), np.nan)
        self.load_tr = np.zeros((n, n_w + 1))
        if record:
            self.goal_tr = np.zeros((n, n_w + 1, 5), dtype=np.float32)
            self.pos_tr = np.zeros((n, n_w + 1, 5), dtype=np.float32)
            self.qpos_tr = np.zeros((n, n_w + 1, model.nq), dtype=np.float64)
        self.tr_cols = PlanarTrace.sensor_columns(lay)
        self._snaps: list = []      # (ids, j, their sensordata rows, their gait-probe fields) not yet computed
        self._subs: list = []       # (ids, j, rec) not yet computed
        # the physics records the substeps of the gait's ticks here (``record_buffer``), one tick's rows
        # after the other's, so that a block's records are one array already when it is computed
        self._arena = np.empty((BLOCK * n, sub, model.nsensordata))
        self._arena_rows = 0
        self._snap_j = None         # the latest trace sample's index

    def snapshot(self, j: int, ids: np.ndarray) -> None:
        """Trace sample j of ids from the chunk's latest sensordata and state (kept; computed by ``flush``)."""
        c = self.chunk
        sd = c.sd[ids]
        self._snaps.append((ids, j, sd, c.probe.gather(c.probe_bound, ids, load_from_sensors=True)))
        self._snap_j = j
        if self.record:
            self.qpos_tr[ids, j] = c.qpos_bound[ids]
            self.pos_tr[ids, j] = sd[:, c.lay.pos]
        if len(self._snaps) >= BLOCK:
            self._flush_snapshots()

    def _flush_snapshots(self) -> None:
        """The kept trace samples, all at once: planar trace, torso roll and pitch, the gait probe."""
        snaps, self._snaps = self._snaps, []
        if not snaps:
            return
        c = self.chunk
        lay, probe = c.lay, c.probe
        ids = np.concatenate([s[0] for s in snaps])
        js = np.concatenate([np.full(s[0].size, s[1]) for s in snaps])
        sd = np.concatenate([s[2] for s in snaps])
        fields = {k: np.concatenate([s[3][k] for s in snaps]) for k in snaps[0][3]}
        self.tr[ids, js] = sd[:, self.tr_cols]
        z = sd[:, lay.torso_zaxis:lay.torso_zaxis + 3].copy()
        self.roll_tr[ids, js] = np.arctan2(-z[:, 1], z[:, 2])    # + = torso leaning right (about +x)
        self.pitch_tr[ids, js] = np.arctan2(z[:, 0], z[:, 2])    # + = torso leaning forward
        # the gait probe: the ticks of two live rollouts or more together; a tick of one on its own,
        # as its matrix products have one row (BLAS's matrix-vector path: other last bits)
        alone = np.concatenate([np.full(s[0].size, s[0].size == 1) for s in snaps])
        parts = [~alone] + [r == np.arange(alone.size) for r in np.flatnonzero(alone)]
        for rows in parts:
            if not rows.any():
                continue
            if not rows.all():
                f, srows, at = {k: v[rows] for k, v in fields.items()}, sd[rows], (ids[rows], js[rows])
            else:
                f, srows, at = fields, sd, (ids, js)
            g = probe.sample(f, srows[:, lay.contact_l] > 0, srows[:, lay.contact_r] > 0, srows)
            self.clear_tr[at] = g["clear"]
            self.loop_tr[at] = g["loop_violation"]
            self.share_tr[at] = g["share_r"]
            self.load_tr[at] = g["load_n"]

    def flush(self) -> None:
        """Compute every kept tick (module doc): the accumulators and traces are then up to date."""
        self._flush_snapshots()
        self._flush_substeps()

    def goals(self, j: int, ids: np.ndarray) -> None:
        """After the controllers' tick of window index j (negative in the stand-up): goals and limiter."""
        c = self.chunk
        if self.record and j >= 0:
            self.goal_tr[ids, j] = c.goal[ids]
        if j == c.k_m0:
            self.clip0 = np.asarray(c.ctl.vel_clip_count, dtype=np.float64).copy()
        if j >= c.k_m0:
            self.torso_clamp[ids] += np.abs(c.goal[ids, 0]) >= self.torso_lim

    def record_buffer(self, na: int) -> np.ndarray:
        """A (na, sub, nsensordata) C-contiguous array for the substeps of the next tick's na rollouts
        (the ``out`` of the batch's rollout), the rows after the previous tick's; valid until the
        block that the tick joins (``substeps``) has been computed."""
        a = self._arena_rows
        self._arena_rows += na
        return self._arena[a:a + na]

    def substeps(self, j: int, ids: np.ndarray, rec: np.ndarray) -> None:
        """The substeps rec (len(ids), sub, nsensordata) of window tick j: the flight runs now (the early
        stop reads them); contacts, velocities, slip and power kept for ``flush`` (rec is kept as it
        is, not copied: the caller does not write to it afterwards)."""
        c = self.chunk
        if j >= c.k_m0:
            lay, sub = c.lay, c.sched.sub
            fl = ~(rec[:, :, lay.contact_l] > 0) & ~(rec[:, :, lay.contact_r] > 0)
            if fl.any():        # flight is rare: most ticks only reset the runs
                r = self.run[ids]; m = self.maxrun[ids]
                for s in range(sub):
                    r = np.where(fl[:, s], r + 1, 0)
                    m = np.maximum(m, r)
                self.run[ids] = r; self.maxrun[ids] = m
            else:
                self.run[ids] = 0
        self._subs.append((ids, j, rec))
        if len(self._subs) >= BLOCK:
            self._flush_substeps()

    def _flush_substeps(self) -> None:
        """The kept substeps, all at once: the contact trace; in the window the contact counts, the
        servo velocities reached, slip and power."""
        subs, self._subs = self._subs, []
        if not subs:
            return
        c = self.chunk
        lay, sub, dt, n = c.lay, c.sched.sub, c.sched.dt_s, c.n
        ids = np.concatenate([s[0] for s in subs])
        js = np.concatenate([np.full(s[0].size, s[1]) for s in subs])
        rec = self._arena[:self._arena_rows]
        if not (rec.shape[0] == ids.size and all(_starts_at(s[2], self._arena, r) for s, r in
                                                 zip(subs, np.cumsum([0] + [s[0].size for s in subs])))):
            rec = np.concatenate([s[2] for s in subs])      # records from elsewhere (not record_buffer's)
        self._arena_rows = 0
        cl = rec[:, :, lay.contact_l] > 0
        crr = rec[:, :, lay.contact_r] > 0
        steps = js[:, None] * sub + np.arange(sub)
        self.contact_tr[ids[:, None], steps] = np.stack([cl, crr], axis=-1)
        win = js >= c.k_m0
        if not win.any():
            return
        if not win.all():
            ids, rec, cl, crr = ids[win], rec[win], cl[win], crr[win]
        # counts: integers, exact in any order
        self.c_l += np.bincount(ids, cl.sum(1), n); self.c_r += np.bincount(ids, crr.sum(1), n)
        self.c_ds += np.bincount(ids, (cl & crr).sum(1), n); self.c_ss += np.bincount(ids, (cl ^ crr).sum(1), n)
        self.c_fl += np.bincount(ids, (~cl & ~crr).sum(1), n)
        tot = np.bincount(ids, None, n)
        self.c_tot += tot * sub
        vel = rec[:, -1][:, lay.vel]        # servo speeds reached (simulated reading)
        self.v_ok += np.bincount(ids, (np.abs(vel) < self.vmax).all(axis=1), n)
        self.v_tot += tot
        self.slipm.add(rec, ids, dt)
        self.powm.add(rec, ids, dt)

    def heading_rad(self, ids: np.ndarray, j: int) -> np.ndarray:
        """The torso heading (rad) of ids at trace sample j (the latest: from the chunk's sensordata)."""
        if j == self._snap_j:
            a = self.chunk.lay.torso_xaxis
            hxy = self.chunk.sd[ids, a:a + 2]
        else:
            self._flush_snapshots()
            hxy = self.tr[ids, j, 4:6]
        return np.arctan2(hxy[:, 1], hxy[:, 0])

    def max_flight_s(self, ids=slice(None)) -> np.ndarray:
        """The longest flight so far of ids."""
        return self.maxrun[ids] * self.chunk.sched.dt_s

    def trace_rows(self, k_end: np.ndarray) -> dict[str, np.ndarray]:
        """The trace metrics (speed, heading error, sway, ...: pengu_sim.metrics.trace_metrics)."""
        self.flush()
        s = self.chunk.sched
        return trace_metrics(self.planar, self.roll_tr, self.chunk.k_m0, k_end, self.chunk.inputs.f, s.dtc_s, s.n_w)

    def measured_columns(self, books, rows: dict) -> tuple[dict, dict]:
        """(columns, velocity readings) from the accumulators, the books (pengu_sim.rollout.decide.Books)
        and the trace metrics rows; the readings are the velocity criterion's, every one measured."""
        self.flush()
        c = self.chunk
        cr, inp, s = c.cr, c.inputs, c.sched
        k_m0, k_end, dt, dtc, sub = c.k_m0, books.k_end, s.dt_s, s.dtc_s, s.sub
        f, ph, la, ha = inp.f, inp.ph, inp.la, inp.ha
        n = c.n
        clip1 = np.where(np.isnan(books.clip_end), np.asarray(c.ctl.vel_clip_count, dtype=np.float64),
                         books.clip_end)
        clip_ticks = clip1 - (self.clip0 if self.clip0 is not None else clip1)
        fw_ok = 1.0 - np.clip(clip_ticks / np.maximum(k_end - k_m0, 1), 0, 1)
        gait = gait_check_metrics(clear=self.clear_tr, loop_violation=self.loop_tr, share_r=self.share_tr,
                                  load_n=self.load_tr, roll=self.roll_tr.astype(np.float64),
                                  pitch=self.pitch_tr.astype(np.float64), contact=self.contact_tr, k_m0=k_m0,
                                  k_end=k_end, sub=sub, f=f, dtc=dtc, weight_n=c.probe.weight_n,
                                  clip_ticks=clip_ticks)
        gait["torso_clamp_frac"] = np.where(k_end > k_m0, self.torso_clamp / np.maximum(k_end - k_m0, 1), np.nan)
        gait.update(self.slipm.columns(np.where(k_end > k_m0, (k_end - k_m0) * dtc * f, 0.0)))
        if c.pert is not None:
            pert = c.pert
            perturb_cols = dict(perturb_roll_deg=np.degrees(pert["roll"]), perturb_pitch_deg=np.degrees(pert["pitch"]),
                                perturb_yaw_deg=np.degrees(pert["yaw"]), perturb_com_lateral_m=c.com_lat)
        else:
            from pengu_sim.perturb import PERTURB_COLUMNS

            perturb_cols = {col: np.zeros(n) for col in PERTURB_COLUMNS}
        readings = dict(
            peak_to_peak=analytic_vel_ok_frac(f, la, ha, ph, scale=0.5, limit_deg_s=cr.vel_limit_deg_s),
            literal=analytic_vel_ok_frac(f, la, ha, ph, scale=1.0, limit_deg_s=cr.vel_limit_deg_s),
            simulated=np.where(self.v_tot > 0, self.v_ok / np.maximum(self.v_tot, 1), np.nan),
            firmware=fw_ok)
        tot = np.maximum(self.c_tot, 1)
        sup = support_fractions(self.contact_tr, k_m0 * sub, k_end * sub, int(round(cr.min_swing_s / dt)))
        win = self.c_tot > 0
        cols = dict(
            fwd_speed_m_s=rows["fwd_speed_m_s"], heading_err_max_deg=rows["heading_err_max_deg"],
            duty_factor=sup["duty_factor"], double_support_frac=sup["double_support_frac"],
            single_support_frac=sup["single_support_frac"],
            com_lateral_amp_m=rows["com_lateral_amp_m"], torso_lateral_amp_m=rows["torso_lateral_amp_m"],
            foot_sideways_speed_m_s=rows["foot_sideways_speed_m_s"],
            max_flight_s=self.max_flight_s(),
            flight_frac=np.where(win, self.c_fl / tot, np.nan),
            duty_factor_raw=np.where(win, (self.c_l + self.c_r) / (2 * tot), np.nan),
            single_support_frac_raw=np.where(win, self.c_ss / tot, np.nan),
            max_swing_s=sup["max_swing_samples"] * dt,
            com_sideways_speed_m_s=rows["com_sideways_speed_m_s"],
            vel_ok_frac_peak_to_peak=readings["peak_to_peak"], vel_ok_frac_literal=readings["literal"],
            vel_ok_frac_simulated=readings["simulated"], vel_ok_frac_firmware=readings["firmware"],
            net_displacement_m=rows["net_displacement_m"], torso_roll_amp_deg=rows["torso_roll_amp_deg"],
            **gait, **perturb_cols, **self.powm.columns(rows["fwd_speed_m_s"], TOTAL_MASS_KG))
        return cols, readings

    def trace(self, books) -> dict[str, np.ndarray]:
        """The per-tick traces of record=True (plots and videos)."""
        self.flush()
        c = self.chunk
        n, s = c.n, c.sched
        return dict(t_s=np.broadcast_to(s.k_settle * s.dtc_s + np.arange(s.n_w + 1) * s.dtc_s, (n, s.n_w + 1)).copy(),
                    **self.planar.as_dict(), torso_roll_rad=self.roll_tr,
                    goal_rad=self.goal_tr, pos_rad=self.pos_tr, qpos=self.qpos_tr, contact=self.contact_tr,
                    clear_m=self.clear_tr, load_share_r=self.share_tr, torso_pitch_rad=self.pitch_tr,
                    k_end=books.k_end.copy(), contact_dt_s=np.full(n, s.dt_s))

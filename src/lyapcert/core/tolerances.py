"""The one tolerances object of lyapcert.

Every numeric threshold used by an algorithm lives here, with its meaning.
A ``Tolerances`` instance is passed explicitly and echoed in every report.
"""

from dataclasses import asdict, dataclass, replace

__all__ = ["Tolerances", "DEFAULT_TOLERANCES"]


@dataclass(frozen=True)
class Tolerances:
    #: LMI: status must be optimal; the margin found is backed off by this
    #: fraction before rounding, so the rounded certificate stays strictly inside.
    lmi_backoff: float = 0.05
    #: LMI: certificates are rounded to rationals with this denominator bound.
    rational_max_denominator: int = 10**9
    #: LMI: a floating-point margin below this (relative to the matrix scale)
    #: is treated as "no margin" (holds-numerically cannot be claimed).
    lmi_min_relative_margin: float = 1e-7
    #: Region engine: maximum number of cells evaluated in one branch and bound.
    region_max_cells: int = 400_000
    #: Region engine: number of seeded random samples for the witness search.
    witness_samples: int = 4096
    #: Region engine: seed of every random sample drawn by lyapcert.
    seed: int = 20261212
    #: Enclosures: stop refining when upper - attained <= this * max(1, |attained|).
    enclosure_relative_gap: float = 1e-6
    #: Symbolic checks: number of random high-precision points used to look for
    #: a witness when simplification does not reach zero.
    identity_probe_points: int = 6
    #: Symbolic checks: decimal digits of the high-precision probe evaluation.
    identity_probe_digits: int = 50
    #: Symbolic checks: a probe residual above this (relative) refutes the identity.
    identity_probe_threshold: float = 1e-30
    #: Simulation: the integrator of the closed-loop runs (scipy's solve_ivp method). LSODA switches between
    #: Adams and BDF steps as the loop turns stiff or not, in compiled code.
    sim_method: str = "LSODA"
    #: Simulation: relative and absolute integration tolerances (spec: 1e-9, 1e-11).
    sim_rtol: float = 1e-9
    sim_atol: float = 1e-11
    #: Simulation: V(t) counts as non-increasing if no increase between output
    #: samples exceeds this times max(1, V(0)) (integration error allowance).
    sim_v_increase_rel: float = 1e-7
    #: Simulation: a run converges if the final error norm is below this.
    sim_converged_error: float = 1e-3
    #: Simulation: minimum horizon in seconds, and horizon factor on 1/|Re s_slow|.
    sim_min_horizon: float = 40.0
    sim_horizon_factor: float = 10.0
    #: Simulation: the longest horizon taken from the linearisation (a lightly damped mode asks for thousands of
    #: seconds); a run that has not converged when this cap bites is inconclusive, with the horizon it would need.
    #: A gain file's ``simulation.t_final`` is a floor the runs always get, even above the cap.
    sim_max_horizon: float = 300.0
    #: Simulation: a confirmed equilibrium stays within this distance of its start.
    sim_equilibrium_drift: float = 1e-6
    #: Simulation: a run whose state leaves this max-norm bound has diverged; it stops there (an event),
    #: and the divergence is its evidence.
    sim_divergence_bound: float = 1e6
    #: Simulation: runs that record what happens and claim nothing (paper 000's O38 sensitivity runs) stop when
    #: an error passes this bound: a diverging loop turns stiff long before 1e6 and would spend its step budget.
    sim_record_divergence_bound: float = 1e3
    #: Simulation: in an envelope test, per-window maxima below this are at integration accuracy; no further
    #: decrease is asked of them.
    sim_window_floor: float = 1e-7

    #: Simulation, paper 000's reduced and DAE runs and paper 001's 6-DOF runs: scipy's explicit 8th-order
    #: method with tight tolerances (those loops are smooth between events, and their claims read small errors).
    sim_precise_method: str = "DOP853"
    sim_precise_rtol: float = 1e-10
    sim_precise_atol: float = 1e-12
    #: Simulation, paper 000: the largest step, the output samples of a run, and the step budget after which a
    #: run is stopped and reported as turned stiff (steps, not seconds, so the cut is reproducible).
    sim_reduced_max_step: float = 5e-3
    sim_reduced_samples: int = 4001
    sim_reduced_step_budget: int = 30000
    #: Simulation, paper 000: a member whose tracking or observer error passes this bound is frozen and flagged.
    sim_reduced_error_bound: float = 1e4
    #: Simulation, paper 000: the loop a·u1 − β|u1| = r is taken as uniquely solvable only where |β/a| < 1 − this.
    sim_loop_solvability_margin: float = 1e-3
    #: Simulation, paper 000's DAE runs: the Baumgarte stabilisation rate α of the constraint (φ̈ + 2αφ̇ + α²φ = 0).
    sim_baumgarte_alpha: float = 20.0
    #: Simulation, paper 001: the largest step and the output samples of a 6-DOF run, and the state norm at which a
    #: run counts as diverged.
    sim_rigid_body_max_step: float = 2e-3
    sim_rigid_body_samples: int = 2001
    sim_rigid_body_divergence: float = 50.0

    def with_(self, **changes) -> "Tolerances":
        return replace(self, **changes)

    def to_dict(self) -> dict:
        return asdict(self)


DEFAULT_TOLERANCES = Tolerances()

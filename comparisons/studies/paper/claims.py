"""The paper's claims as data: for each, the figure, the paper's words, what is measured on which scenarios
(``comparisons.studies.paper.measures``), the rule that decides it, and where the suite reads the paper differently.

The catalogue is evaluated on a run's trajectories by ``comparisons.studies.paper.table``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from comparisons.studies.paper.measures import (
    Measure,
    coupled_peak_deg,
    coupling_ratio,
    decreasing,
    excursion_minutes,
    excursion_orbits,
    first_reversal_orbits,
    max_diff_deg,
    peak_deg,
    rate_change_after_deployment,
    tip_frequency_ratio,
    tip_ratio_after,
    tumbling_minutes,
    tumbling_orbits,
)


@dataclass(frozen=True)
class Claim:
    """One claim of the paper: what it says, what is measured, and the rule its value must meet."""

    id: str
    figure: str
    statement: str  # the paper's words (paraphrased closely)
    quantity: str  # what is measured, with unit
    measure: Measure
    rule: str  # the verdict rule, in words
    holds: Callable[[float], bool]
    note: str = ""  # why the suite differs from the paper, where it does


EXCURSION = "large excursion: first |roll| or |yaw| > 60 deg"
TUMBLE = "tumbling: hub out of its potential well, docs/motion.md (never: bounded libration over the run)"
ROLL_RATE_CASES = ["gg_roll_rate_0p25", "gg_roll_rate_0p5", "gg_roll_rate_1p0"]
CLAIMS: list[Claim] = [
    Claim("3a", "Fig. 3", "Pitch impulse phi'(0) = theta' gives a large (about 35 deg) pitch motion",
          "peak |pitch| [deg], 100 m flexible", peak_deg("gg_pitch_impulse_fixed_flexible", "pitch_rad"),
          "within 30-40 deg", lambda v: 30.0 <= v <= 40.0,
          "The rigid closed form sin^2 phi_max = I_z / (3 (I_y - I_x)) gives 35.3 deg with the hub's I22 = 18 about "
          "the boom axis (the library's reading), 39.6 deg with it along track (the literal one)."),
    Claim("3b", "Fig. 3", "Virtually no roll/yaw coupling for the planar pitch impulse",
          "peak |roll| [deg]", peak_deg("gg_pitch_impulse_fixed_flexible", "roll_rad"),
          "below 0.1 deg", lambda v: v < 0.1),
    Claim("3c", "Fig. 3", "Without deployment the flexible booms' pitch response is identical to the rigid one",
          "max |pitch flexible - rigid| [deg], 100 m",
          max_diff_deg("gg_pitch_impulse_fixed_flexible", "gg_pitch_impulse_fixed_rigid", "pitch_rad"),
          "below 1 deg", lambda v: v < 1.0),
    Claim("3d", "Fig. 3", "During deployment, slight early vibration makes a noticeable difference in pitch",
          "max |pitch flexible - rigid| [deg], deploying",
          max_diff_deg("gg_pitch_impulse_deploying_flexible", "gg_pitch_impulse_deploying_rigid", "pitch_rad"),
          "above 0.5 deg", lambda v: v > 0.5),
    Claim("3e", "Fig. 3", "Deployment causes an early reversal of the pitch motion (momentum conservation)",
          "first pitch-rate reversal [orbit], deploying", first_reversal_orbits("gg_pitch_impulse_deploying_flexible"),
          "before 0.1 orbit", lambda v: v < 0.1),
    Claim("4", "Fig. 4", "A roll impulse psi'(0) = theta' gives large roll/yaw displacements within half an orbit "
          "(the paper: 'unstable', see 4t)", f"{EXCURSION} [orbit], 100 m flexible",
          excursion_orbits("gg_roll_impulse_fixed_flexible"), "before 0.5 orbit", lambda v: v < 0.5),
    Claim("4t", "Fig. 4", "A roll impulse psi'(0) = theta' makes the motion unstable within half an orbit",
          f"{TUMBLE} [orbit], 100 m flexible", tumbling_orbits("gg_roll_impulse_fixed_flexible"),
          "before 0.5 orbit", lambda v: v < 0.5,
          "Roll about the along-track axis stays near 31 deg (yaw 32 deg) and the hub in its well; the rigid twin "
          "tumbles within half an orbit from psi'(0) = 1.9 theta' (docs/paper-reproduction.md, 'Readings'). In "
          "the literal readings (roll about the local vertical) roll peaks near 75 deg and swings back, tumbling "
          "from 1.029 theta' (tests/comparisons/test_motion.py)."),
    Claim("4c", "Fig. 4", "A roll impulse psi'(0) = theta' gives large amplitudes in both yaw and pitch",
          "smaller of peak |yaw|, peak |pitch| [deg], 100 m flexible",
          coupled_peak_deg("gg_roll_impulse_fixed_flexible"),
          "above 5 deg", lambda v: v > 5.0,
          "5 deg is the paper's own scale: it calls Fig. 7's librations 'less than 5 deg' small and Fig. 3's 35 deg "
          "large."),
    Claim("4r", "Fig. 4", "... for rigid booms as well (large displacements)",
          f"{EXCURSION} [orbit], 100 m rigid", excursion_orbits("gg_roll_impulse_fixed_rigid"),
          "before 0.5 orbit", lambda v: v < 0.5),
    Claim("4rt", "Fig. 4", "... for rigid booms as well (unstable)",
          f"{TUMBLE} [orbit], 100 m rigid", tumbling_orbits("gg_roll_impulse_fixed_rigid"),
          "before 0.5 orbit", lambda v: v < 0.5),
    Claim("5", "Fig. 5", "With deployment, large displacements also occur within less than 0.5 orbit",
          f"{EXCURSION} [orbit], deploying flexible", excursion_orbits("gg_roll_impulse_deploying_flexible"),
          "before 0.5 orbit", lambda v: v < 0.5),
    Claim("6", "Fig. 6", "The larger the roll rate, the earlier the large displacements (the paper: 'the instability',"
          " see 6t)", "large excursions come earlier for psi'(0) = 0.25, 0.5, 1 theta' (1 = yes)",
          decreasing([excursion_orbits(n) for n in ROLL_RATE_CASES]), "= 1", lambda v: v == 1.0,
          "The paper does not give its three rates; with 0.25, 0.5 and 1 theta' roll and yaw stay below 60 deg for "
          "an orbit: the trend needs larger rates to show (the rigid Fig. 4 case passes 60 deg within half an "
          "orbit from 1.6 theta')."),
    Claim("6t", "Fig. 6", "The larger the roll rate, the earlier the instability",
          "tumbling comes earlier for psi'(0) = 0.25, 0.5, 1 theta' (1 = yes; each must tumble)",
          decreasing([tumbling_orbits(n) for n in ROLL_RATE_CASES]), "= 1", lambda v: v == 1.0,
          "None of the three rates tumbles within an orbit; the rigid Fig. 4 case tumbles within half an orbit "
          "from 1.9 theta' (0.41 orbit; 2 theta': 0.30). (Literal readings: tumbling from 1.029 theta', at 0.66 "
          "orbit, and 0.14 orbit for 2 theta'.)"),
    Claim("6c", "Fig. 6", "The strong coupling effects persist even for a small disturbance",
          "larger of peak |yaw|, |pitch| over peak |roll| for psi'(0) = 0.25 theta' [-]",
          coupling_ratio("gg_roll_rate_0p25"), "above 0.5", lambda v: v > 0.5,
          "'Strong': the coupled angle reaches at least half the disturbed one."),
    Claim("7s", "Fig. 7", "Symmetric 5 % tip displacements produce no pitching",
          "peak |pitch| [deg]", peak_deg("gg_tip_planar_symmetric", "pitch_rad"),
          "below 0.1 deg", lambda v: v < 0.1),
    Claim("7a", "Fig. 7", "Antisymmetric 5 % tip displacements give a peak pitch of about 8 deg",
          "peak |pitch| [deg]", peak_deg("gg_tip_planar_antisymmetric", "pitch_rad"),
          "within 6-10 deg", lambda v: 6.0 <= v <= 10.0),
    Claim("7o", "Fig. 7", "Displacing one boom by 5 % gives librations below 5 deg",
          "peak |pitch| [deg]", peak_deg("gg_tip_planar_one_boom", "pitch_rad"),
          "below 5 deg", lambda v: v < 5.0),
    Claim("7f", "Fig. 7", "The vibration frequency differs considerably between the symmetric and the other cases",
          "tip frequency antisymmetric / symmetric [-]",
          tip_frequency_ratio("gg_tip_planar_symmetric", "gg_tip_planar_antisymmetric"),
          "differs from 1 by more than 10 %", lambda v: abs(v - 1.0) > 0.10),
    Claim("8s", "Fig. 8c", "Symmetric 1 % displacement: about 1 deg of roll after half an orbit",
          "peak |roll| over the first half orbit [deg]", peak_deg("gg_tip_3d_symmetric", "roll_rad", 0.5),
          "within 0.5-2 deg", lambda v: 0.5 <= v <= 2.0),
    Claim("8b", "Fig. 8b", "Antisymmetric 1 % displacement: roll and yaw unexcited, peak pitch about 1.5 deg",
          "peak |pitch| [deg]", peak_deg("gg_tip_3d_antisymmetric", "pitch_rad"),
          "within 1-2 deg", lambda v: 1.0 <= v <= 2.0),
    Claim("8a", "Fig. 8a", "One boom displaced by 1 %: roll and yaw grow to large displacements within half an orbit",
          f"{EXCURSION} [orbit]", excursion_orbits("gg_tip_3d_one_boom"), "before 0.5 orbit", lambda v: v < 0.5),
    Claim("8at", "Fig. 8a", "One boom displaced by 1 %: roll and yaw drive the system unstable within half an orbit",
          f"{TUMBLE} [orbit]", tumbling_orbits("gg_tip_3d_one_boom"), "before 0.5 orbit", lambda v: v < 0.5),
    Claim("9r", "Fig. 9", "Spinning deployment: the pitch rate is constant after deployment",
          "spread of omega_z after the last stop [% of the initial spin]",
          rate_change_after_deployment("spin_deploy_flexible", 300.0), "below 2 %", lambda v: v < 2.0,
          "Relative to the de-spun rate (~0.003 rad/s) the booms' vibration modulates it by ~26 % in both models "
          "(rigid booms: 3 %, the gravity-gradient torque); on the paper's scale that is flat."),
    Claim("9o", "Fig. 9", "No out-of-plane librations during the spinning deployment",
          "peak |roll| [deg]", peak_deg("spin_deploy_flexible", "roll_rad"),
          "below 0.1 deg", lambda v: v < 0.1),
    Claim("9t", "Fig. 9", "Tip oscillations stay much below 1 % of the boom length after 0.05 orbit",
          "peak |tip| / L after 0.05 orbit [%]", tip_ratio_after("spin_deploy_flexible", 0.05),
          "below 1 %", lambda v: v < 1.0),
    Claim("9f", "Fig. 9", "The effect of flexibility on the spinning deployment is essentially negligible",
          "max |pitch flexible - rigid| [deg]", max_diff_deg("spin_deploy_flexible", "spin_deploy_rigid", "pitch_rad"),
          "below 2 % of the pitch travel (~10 deg)", lambda v: v < 10.0),
    Claim("10", "Fig. 10", "Displacing boom 1 at the start of deployment still fails to excite roll/yaw",
          "peak |roll| [deg]", peak_deg("spin_deploy_boom1_displaced", "roll_rad"),
          "below 0.1 deg", lambda v: v < 0.1),
    Claim("11", "Fig. 11", "A roll/yaw impulse of 10 % of the spin rate gives large roll/yaw displacements in less "
          "than 11 min", f"{EXCURSION} [min]", excursion_minutes("spin_deploy_roll_yaw_impulse"),
          "before 11 min", lambda v: v < 11.0),
    Claim("11t", "Fig. 11", "A roll/yaw impulse of 10 % of the spin rate leads to tumbling in less than 11 min",
          "tumbling: spin axis turned past 90 deg from the orbit normal [min] (never: bounded)",
          tumbling_minutes("spin_deploy_roll_yaw_impulse"), "before 11 min", lambda v: v < 11.0,
          "The spinning hub's test (docs/motion.md): its pitch circulates by design, its spin axis must stay in the "
          "orbit-normal hemisphere."),
]  # fmt: skip

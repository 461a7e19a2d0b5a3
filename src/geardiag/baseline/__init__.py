"""Baseline mode: a record against a healthy record of the same machine, no model needed.

Where no torsional model of a machine exists (a test rig, a gearbox whose inertias and
stiffnesses nobody knows), the question a condition-monitoring engineer can still answer is
"has it changed since it was healthy?". :func:`compare` answers it from the kinematics alone
(tooth numbers and topology: :meth:`geardiag.params.Drivetrain.missing_for_model` may list
everything else), in a line of stages:

1. **angle**: each record's rotor angle, from the given constant speed or a tachometer, or
   tracked from the phase of its strongest mesh line (:func:`geardiag.condition.follow_mesh_line`,
   as the model-based diagnosis tracks it, so a varying speed is followed) at a speed read off
   the mesh lines and checked against every stage
   (:meth:`geardiag.analysis.speed.SpeedEstimate.inconsistency`); both records are resampled
   at constant steps of rotor angle (:func:`geardiag.analysis.order.angular_resample`), so
   every frequency below is an order (cycles per rotor revolution) and a record whose sample
   rate is unknown is still read right: only the ratio of its lines to each other matters;
2. **segments**: the reference is cut into K segments of S whole rotor revolutions, the test
   into as many of the same length as it holds;
3. **features** of each segment: RMS [dB] and kurtosis of the record; for each gear, FM0,
   FM4 and NA4 on the synchronous average of that gear's rotation relative to its mesh
   (the sun and planets relative to the carrier, the ring on the carrier, a parallel gear on
   its shaft; NA4 normalised by the reference's mean residual variance, its run history)
   and the sideband energy ratio of its stage's first mesh line at the gear's repetition
   frequency; for each gear's comb j f_rep (sun f_s - f_c per planet or n (f_s - f_c) summed,
   planet f_m / Z_p, ring f_c or n f_c, a parallel gear its shaft rate:
   :func:`geardiag.frequencies.characteristic_frequencies`), the power of the lines that
   belong to that gear alone (:func:`geardiag.analysis.gear_combs.exclusive_lines`) over the
   reference's strongest mesh line, in dB;
4. **thresholds and verdict** (:mod:`geardiag.analysis.change`): each feature's test mean
   against the reference segments' mean and spread, at a false-alarm probability alpha / M
   for M features (alpha = :data:`geardiag.analysis.change.DEFAULT_FALSE_ALARM` for the
   whole comparison); "changed" when any feature moved past its threshold, and the gear
   whose comb rose most past its own threshold is ``fault_gear``. **Speed-matched** where
   the reference's segments' mean speeds span at least :data:`MATCH_SPAN` (1 %) and the
   test's mean speed lies among them: each feature is judged against the reference's
   least-squares line over its segments' speeds, read at the test's mean speed
   (:func:`geardiag.analysis.change.compare_matched`, exact under its linear model), so a
   feature that follows the speed (a line passing a resonance, a load that follows the
   speed) is not taken for the reference's noise; ``speed_matched`` and each segment's speed
   say so in the result.

The RMS level moves with the load (a linear drivetrain's vibration scales with its torque),
so its threshold carries an allowance of 20 log10(1 + ``operating_tolerance``) dB: two
records of a machine compared at loads 10 % apart must not differ by that alone; NA4, the
fourth power of the residual over the reference's variance squared, likewise carries
40 log10(1 + ``operating_tolerance``) dB. Every other feature is a ratio the sensor's gain and
the load cancel from (the comb levels are relative to a mesh line of the same segment).
The ratio features are compared in dB (:data:`DB_OF`): a ratio whose denominator is a noisy
amplitude (FM0 over the mesh harmonics, SER over its carrier) has a heavy upper tail, which
the t test's normal model misses at the small per-feature false-alarm probabilities of many
features (measured: 13 % false alarms on pure noise at a 5 % budget with the raw ratios);
its logarithm, a difference of two log amplitudes, is close to normal. ``gears`` restricts the
gear features and combs judged to those gears' (a shared comb, ``gear2+gear3``, is kept); RMS and
kurtosis, the record's own, are always judged.

Quantity: a signal that sums all planets (the sun's speed, a later stage's force) reads the
summed combs n f_sc and n f_c; any other (one planet's force, an accelerometer, a quantity not
given) reads every planet's comb, f_sc and f_c, which holds the summed comb as a subset.
"""

from geardiag import callable_module
from geardiag.baseline.angle import rotor_angle
from geardiag.baseline.comparison import MATCH_SPAN, Comparison, compare, compare_files
from geardiag.baseline.plans import DEFAULT_SEGMENTS, OPERATING_TOLERANCE, CombPlan, GearPlan, comb_plans, gear_plans

__all__ = ["DEFAULT_SEGMENTS", "OPERATING_TOLERANCE", "MATCH_SPAN", "GearPlan", "CombPlan", "gear_plans", "comb_plans",
           "rotor_angle", "Comparison", "compare", "compare_files"]

callable_module(__name__, compare)  # geardiag.baseline(test, reference, case, ...) calls compare()

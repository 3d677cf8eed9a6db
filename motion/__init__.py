"""motion: key poses -> motion curves (Zhu et al. 2012, section 6). Pure numpy, no bpy.

Entry point: ``motion.build.build_motion(pose_plan, fps=30.0)`` (posing.model.PosePlan) ->
``motion.model.PerformanceMotion``. Modules: timing (keystroke phases), keys (key and
pedal curves, key surfaces), reaching (minimum-jerk profile), wrist_arc (eq. 17),
compensation (6.3), finger_dependence (eqs. 18-19), fingertips (IK targets and
influence), finger_reach (fingertip targets in reach), legato (held keys the wrist waits
for), posing_input (key poses as arrays), constants (every number, with sources). Every
wrist place (key poses, legato arrivals) is the posing stage's: motion moves between them.
"""

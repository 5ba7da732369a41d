# The simulated world of the experiments: the physical parameters fitted so that the paper's own
# controller configuration (config/tiago_gripper.yaml: f_theta 0.21 N, one sample, 100 Hz,
# Kp 1.9, Ki 3.2, k of Table II) and the open-loop baseline reproduce the paper's Table II and
# experiment 1 on the MuJoCo plant. `tactile-grasp simulate calibration` prints the fit, cell by
# cell; docs/simulation_calibration.md says how each value was found. Both plants use them, so
# that the two are judged on the same world and seeds. SI units: m, N, s.

placement:
  # "A constant offset to one of the fingers" (sec. IV): the object's surface stands this far
  # from the near finger's open sensing surface. Fitted to the tape roll's (the only diameter
  # the paper gives) open-loop displacement, 12.3 mm.
  clearance: 0.0112
  jitter: 0.0008          # m, standard deviation of where a trial's object really stands

# m, the diameters the paper does not give, from the same clearance and the open-loop
# displacements 15.8 (styrofoam) and 9.3 mm (bottle): a 44 mm cylinder and a 57 mm bottle.
object_diameters:
  styrofoam: 0.044
  glass_bottle: 0.057

table_friction:
  # Object on table, drawn once per trial (the table is wiped, objects are put down anew):
  # normal(mean, std), at least `minimum`. Fitted to the tactile tape roll's 4.9 +- 1.9 mm: the
  # roll's sliding friction (0.12 N at 0.25) lies below f_theta, so its first touch is found
  # only when the noise crosses the threshold.
  mean: 0.25
  std: 0.06
  minimum: 0.05
  kinetic_ratio: 0.8      # 1, the 1-D plant's kinetic / static (MuJoCo has one coefficient)

sensor:
  rate: 100.0             # Hz, the paper's publisher
  # s, from acquisition to the controller: the LabJack's command/response cycle, the publisher's
  # moving average (window 4: 15 ms of group delay), ROS transport and the gripper's command
  # path, lumped. Fitted to the tactile bottle's 1.6 +- 0.5 mm.
  latency: 0.08
  # N, both cells: between the 0.04 N the coin sensitivities imply and the 0.055 N f_theta at
  # Table I's largest reading implies (DESIGN.md, "Realism of the simulated evidence").
  noise_std: 0.045

servo:
  # N/m, the finger's position gain: checked from 400 to 2000. With the fitted latency the
  # paper's force loop is near its stability limit: at 1300 N/m and above it settles into a
  # limit cycle of +-0.7 N (the paper's forces are smooth), at 400 N/m the bottle is never
  # pushed. 1000 N/m squeezes the open-loop tape roll to 30.4 mm (the paper's 28 +- 1.5 mm).
  stiffness: 1000.0
  # N, where the current protection settles after 2 s above it. A bound, not a fit: at or above
  # the 10.2 N the servo reaches at the closed command, so that the protection does not cut the
  # open-loop squeeze (at the plants' default 6 N the roll stays at 39 mm). The decay of the
  # open-loop forces in the paper's Fig. 4 is therefore not reproduced.
  continuous_effort: 12.5

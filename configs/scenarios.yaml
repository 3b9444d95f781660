# The paper's scenarios (Sone, Sato, Kanamiya, section 4), in degrees and seconds.
# Used by `rn-gym reproduce` and by the envs' `options={"scenario": "paper"}`.
inspect:
  q_start_deg: [90, -20, 180, 110, 0, 20, 0]
  # rotation axis of the hand camera, in the initial base frame: (0, cos 30deg, -sin 30deg),
  # chosen away from the inspection law's singular axes and from joint 7's own axis
  axis_base: [0.0, 0.8660254037844386, -0.5]
  angle_deg: 180.0
  duration_s: 10.0
deploy:
  # the stowed configuration of our robot: arm folded against the base (ETS-VII style)
  q_stowed_deg: [330, -135, 90, 100, 180, 180, 0]
  duration_s: 30.0
ptp:
  q_start_deg: [140, -10, 0, -100, 180, 180, 0]
  q_goal_deg: [300, -40, 0, -60, 180, 180, 0]
  duration_s: 30.0

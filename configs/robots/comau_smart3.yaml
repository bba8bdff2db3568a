# COMAU SMART3-S2 constrained to a vertical plane: the 3-link case study of the
# paper (§V-A, §V-B).  Parameters are Table II's E[θ^ML] and Var[θ^ML], in
# Table I order (gamma7..gamma9 read as viscous friction, as Table I says).
format: hosmo-robot/1
name: COMAU SMART3-S2 (planar, joints 1-3)
joints: 3
lengths: [0.65, 0.6576, 0.34]          # l1, l2, l3 (m)
gravity: 9.81                          # m/s², along -y; q = 0 puts every link along +x
sample_time: 0.001                     # controller period (s)
torque_limits: [1825, 528, 71]         # N·m
reducer_ratios: [207, 60, 37]          # motor turns per joint turn
sensors:
  resolver_bits: 16                    # resolvers on the motors, before the reducers
  dac_bits: 12                         # torque command D/A over ±limit
parameters:
  names: [gamma1, gamma2, gamma3, gamma4, gamma5, gamma6, gamma7, gamma8, gamma9]
  values:    [0.297, 10.07, 87.91, 57.03, 9.21, 0.316, 66.3, 14.71, 8.29]
  variances: [0.003, 0.04,  0.2,   0.06,  0.02, 0.003, 0.3,  0.1,   0.02]

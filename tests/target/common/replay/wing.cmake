# Target replays of the wing scenarios (included when wing is in FW_SYSTEMS). wing-u15-lco
# runs open loop until 15 s: 17,000 periods cover the switch-on into the limit cycle.
timing_add_replay(wing-u20 RIG_HEADER wing_rig.hpp RIG_TYPE replay::WingU20Rig LIBS fw_app_wing hal_can STEPS 3000)
timing_add_replay(wing-u15-lco RIG_HEADER wing_rig.hpp RIG_TYPE replay::WingU15Rig LIBS fw_app_wing hal_can STEPS 17000)

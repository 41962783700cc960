# Target replays of the robot scenarios (included when robot is in FW_SYSTEMS).
timing_add_replay(robot-vfc RIG_HEADER robot_rig.hpp RIG_TYPE replay::RobotVfcRig LIBS fw_app_robot hal_can STEPS 3000)
timing_add_replay(robot-nf RIG_HEADER robot_rig.hpp RIG_TYPE replay::RobotNfRig LIBS fw_app_robot hal_can STEPS 3000)

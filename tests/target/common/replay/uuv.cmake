# Target replay of uuv-track (included when uuv is in FW_SYSTEMS).
timing_add_replay(uuv-track RIG_HEADER uuv_rig.hpp RIG_TYPE replay::UuvTrackRig LIBS fw_app_uuv hal_can STEPS 3000)

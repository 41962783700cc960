# UUV robust position tracking (thesis chapter 4).
fw_add_core(fw_control_uuv)

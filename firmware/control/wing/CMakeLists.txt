# Wing section with trailing-edge flap (thesis ch. 3): output-feedback model, K-filters,
# adaptive backstepping, flap actuator extension.
fw_add_core(fw_control_wing)

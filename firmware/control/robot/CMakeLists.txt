# Robot arm controllers (thesis chapter 2): adaptive velocity field and navigation function.
fw_add_core(fw_control_robot)

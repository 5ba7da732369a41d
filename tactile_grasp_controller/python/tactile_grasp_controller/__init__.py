"""Python side of tactile_grasp_controller: bindings, experiments, analysis (later issues)."""

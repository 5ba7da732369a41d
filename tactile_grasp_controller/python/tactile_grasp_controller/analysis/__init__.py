"""Bag analysis, without ROS: recordings of grasps (robot or simulation) into events,
metrics, tables and figures. `recording` streams a bag into grasps, `grasp_metrics` measures
one grasp, `tables` summarises many, `figures` draws them."""

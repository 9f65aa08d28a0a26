"""The georeferenced treatment record: road segments with friction, temperature and the
material placed, written to a GeoPackage while driving, exported to CSV and summed up in
a shift report. No rclpy here; treatment_logger_node feeds it."""

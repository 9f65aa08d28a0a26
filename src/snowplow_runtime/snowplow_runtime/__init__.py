"""What every node of the snowplow graph shares: its main() (node_main), its /diagnostics
report (diagnostics) and the unit conversions at the graph's edges (units, no rclpy).
"""

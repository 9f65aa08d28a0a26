"""What every node of the snowplow graph shares: its main() and its /diagnostics report.

Installed with friction_msgs, the one package every node package depends on.
"""

"""The nodes of the snowplow graph, in start-up order, as (package, executable).

One list for everything that starts the whole graph: the demo, the workspace tests and
the launch file for truck users. The offline piezo analysis is not part of it.
"""

GRAPH: tuple[tuple[str, str], ...] = (
    ('friction_sensing', 'steering_compensation_node'),
    ('friction_sensing', 'filter_node'),
    ('friction_sensing', 'change_detector_node'),
    ('roadwatch_driver', 'roadwatch_node'),
    ('applicator_control', 'controller_node'),
    ('applicator_control', 'relay_node'),
    ('daq_driver', 'daq_node'),
)
"""The DAQ starts last: a recorded source then finds its subscribers waiting."""

VEHICLE_INPUTS: tuple[tuple[str, str], ...] = (
    ('daq_driver', 'vehicle_bus_node'),
    ('daq_driver', 'gnss_node'),
)
"""The truck's own speed, yaw rate, steering angle and position (J1939 bus and GNSS)."""

RECORD: tuple[tuple[str, str], ...] = (
    ('applicator_control', 'treatment_logger_node'),
)
"""The shift's georeferenced treatment record."""

TRUCK_GRAPH: tuple[tuple[str, str], ...] = VEHICLE_INPUTS + RECORD + GRAPH
"""What the truck runs (the launch file and config/truck.yaml): the vehicle inputs first,
so that daq_node finds its speed source, and the record before the data flows. The demo
and the graph tests run GRAPH, with daq_node's simulated analog speed."""

OPTIONAL: tuple[tuple[str, str], ...] = (
    ('applicator_control', 'cab_display_node'),
    ('applicator_control', 'fleet_link_node'),
)
"""Nodes a truck runs when it has the part they serve (a cab tablet on its network, a
district map service to report to), each started with `ros2 run` and its own parameter
file (config/cab_display.yaml, config/fleet_link.yaml): not in the launch file."""

# fleet_link_node: the truck's link to the district's friction map (Zenoh).
fleet_link_node:
  ros__parameters:
    agency: district
    truck: ""                      # this truck's name, its Zenoh user; "": the host name
    router: tcp/127.0.0.1:7447     # the district router's endpoint
    outbox_file: ""                # empty: ~/.ros/fleet_outbox.sqlite
    credentials_file: ""           # user:password file with this truck's line; empty: none
    ack_timeout_s: 2.0
    hint_enabled: false            # pre-treatment hint: off by default
    hint_radius_m: 500.0
    hint_max_age_s: 1800.0
    hint_mu_below: 0.6
    hint_period_s: 5.0

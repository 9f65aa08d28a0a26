# Defaults of cab_display_node: the driver's page on the cab tablet.
#   ros2 run applicator_control cab_display_node --ros-args --params-file cab_display.yaml
cab_display_node:
  ros__parameters:
    host: 127.0.0.1               # 0.0.0.0 to serve the tablet on the cab's own network
    port: 8080                    # http://<truck computer>:8080/
    push_period_s: 0.1            # s between updates sent to the page (10 Hz)
    stale_s: 1.0                  # s; older friction, decision, relay or controller data is stale
    mu_red_below: 0.3             # friction below this is red
    mu_yellow_below: 0.6          # below this yellow (report §3.2: low friction), else green
    controller: controller_node   # node whose ~/set_mode and ~/manual_blast the buttons call

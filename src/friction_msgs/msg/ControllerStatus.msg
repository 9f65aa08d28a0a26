# What the controller does and would do, for the cab (applicator/controller_status, latched).

string MODE_AUTOMATIC=automatic   # the law switches the applicator
string MODE_ADVISORY=advisory     # the law runs; the commands stay OFF
string MODE_OFF=off               # no application, no manual blast

std_msgs/Header header          # stamp: when the status was taken
string mode                     # MODE_*
bool would_apply                # the law would treat here (in any mode)
bool command_on                 # the last command to the relay is ON
string reason                   # why, in words
float64 blast_remaining_s       # s left of a manual blast; 0 when none
uint32 last_request_id          # id of the newest ~/set_mode request answered
uint32 blast_presses            # manual blast presses since start-up
float64 rate_lb_per_lane_mile   # lb per lane mile the law would use; 0 when it would not apply
string fleet_hint_truck         # truck of the nearest usable fleet hint; empty when none
float64 fleet_hint_age_s        # s since that truck reported the spot; 0 when none
float64 fleet_hint_distance_m   # m from this truck's fix to the reported spot; 0 when none
bool fleet_hint_active          # the spreading (pending or on) is driven by that hint

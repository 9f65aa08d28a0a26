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

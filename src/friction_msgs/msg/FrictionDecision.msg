# The change detector's low-friction decision as stamped state (report §1.4.5, §3.2),
# published at a fixed rate, at start-up, on every change and after a parameter change,
# so a consumer can tell a live decision from one that has stopped coming.

uint8 DECISION_UNKNOWN=0        # no decision: settling after a start, a restart or a gap
uint8 DECISION_HIGH=1           # friction not low
uint8 DECISION_LOW=2            # low friction

std_msgs/Header header                  # stamp: acquisition time of the newest sample decided on
uint64 sequence                         # raw sample sequence number of that sample
uint8 decision                          # DECISION_*
string reason                           # why the decision is unknown; empty otherwise
builtin_interfaces/Time change_stamp    # estimated time the wheel crossed the change behind it
float64 mu_level                        # friction level the decision rests on, dimensionless
float64 mu_on_below                     # the rule decided by (report §3.2): low below this,
float64 mu_off_at                       # and low friction clears at or above this (0, 0: not stated)

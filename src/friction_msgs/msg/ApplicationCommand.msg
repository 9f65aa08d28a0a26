# A command to the de-icing applicator (report chapter 3). Rates follow the MnDOT
# application-rate table (report appendix), which is in pounds per mile.

string MATERIAL_SALT_BRINE_PREWET="salt_brine_prewet"     # salt prewetted/pretreated with salt brine
string MATERIAL_SALT_BLEND_PREWET="salt_blend_prewet"     # salt prewetted/pretreated with other blends
string MATERIAL_DRY_SALT="dry_salt"
string MATERIAL_WINTER_SAND="winter_sand"                 # abrasives

std_msgs/Header header                      # stamp: when the command was issued
bool apply                                  # true = spread material, false = stop
builtin_interfaces/Time valid_until         # lease of an ON: the relay switches OFF at this
                                            # time unless a newer command renews it; an ON
                                            # without a lease (0) is refused
float64 rate_lb_per_lane_mile               # lb per lane-mile (MnDOT two-lane-mile rate / 2)
float64 rate_lb_per_two_lane_mile           # lb per two-lane mile, as in the MnDOT table
string material                             # MATERIAL_*
string reason                               # why, e.g. "mu 0.21 < 0.60 and pavement -12.0 C < -9.4 C"
builtin_interfaces/Time effective_time      # when the edge must take effect at the applicator
bool late                                   # true: too fast to reach the measured spot in time
float64 lost_length                         # m, road length this edge misses because it is late

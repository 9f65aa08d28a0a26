# One road segment of the treatment record: where the truck was, the friction and
# temperatures there, and the material the relay really placed (report §3.1–3.2; MnDOT
# rates of the report's appendix are per lane-mile).

uint8 DECISION_UNKNOWN=0        # FrictionDecision.DECISION_*, in effect on the segment
uint8 DECISION_HIGH=1
uint8 DECISION_LOW=2

uint8 FLAG_NO_FIX=1             # no GNSS position at the start or end: latitude/longitude empty
uint8 FLAG_ESTIMATE_INVALID=2   # some friction samples were invalid
uint8 FLAG_TEMPERATURE_STALE=4  # a pavement or air temperature was missing or too old
uint8 FLAG_RELAY_UNKNOWN=8      # the relay state was missing, too old or OUTPUT_UNKNOWN
uint8 FLAG_RATE_UNKNOWN=16      # the relay was ON without a known ON command: 0 lb counted
uint8 FLAG_SAMPLE_GAP=32        # friction samples were missing: distance bridged over the gap

std_msgs/Header header                  # stamp: end of the segment
uint64 segment_id                       # row id in the shift's GeoPackage
string shift                            # shift file name (without .gpkg)
builtin_interfaces/Time start_time
builtin_interfaces/Time end_time
float64 start_distance                  # m, odometer of the shift at the start
float64 length                          # m of road (integral of the speed)
float64 speed                           # m/s, mean
float64[] latitude                      # deg (WGS 84), path from start to end; empty: no fix
float64[] longitude                     # deg
float64 mu_mean                         # dimensionless, over valid samples; NaN if none
float64 mu_min                          # dimensionless
float64 mu_valid_share                  # share of samples with a valid estimate, 0..1
uint8 decision                          # DECISION_*
float64 pavement_temperature            # degC, mean; NaN if none fresh
float64 air_temperature                 # degC, mean; NaN if none fresh
bool applicator_on                      # the relay read back ON on this segment
float64 time_on                         # s the relay was ON
float64 treated_length                  # m of road driven with the relay ON
string material                         # ApplicationCommand.MATERIAL_*; empty while off
float64 rate_lb_per_lane_mile           # lb per lane-mile set by the ON command; 0 while off
float64 material_placed                 # lb = rate x treated lane-miles
uint8 flags                             # FLAG_* bits, 0 = every input good

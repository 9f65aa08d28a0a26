# State of the applicator relay output (report §3.1: a digital output drives a solid-state
# relay wired in parallel with the Force America "Burst" switch).

uint8 OUTPUT_OFF=0              # the output reads back OFF
uint8 OUTPUT_ON=1               # the output is ON: the applicator spreads
uint8 OUTPUT_UNKNOWN=2          # the level could not be driven or read back: an ERROR

std_msgs/Header header          # stamp: when the state was sampled
uint8 output                    # OUTPUT_*
bool relay_output               # electrical level on the digital output (true = high);
                                # meaningless when output is OUTPUT_UNKNOWN
bool applicator_on              # true only when output is OUTPUT_ON
builtin_interfaces/Time lease_expiry  # when the current ON ends unless renewed; 0 when OFF
string hardware_watchdog        # external watchdog heartbeat: "absent", "toggling" or "stopped"
bool commanded_on               # state requested by the last command
float64 last_command_age        # s since the last command was received; -1 if none yet
string fault                    # empty when healthy; otherwise why the output was forced off
string backend                  # output backend in use: sim, gpiod or comedi

# Tire-road friction estimates for one batch of consecutive raw samples, one value per
# sample, in the order of the WheelSamples batch they were computed from.

uint8 FILTER_BUTTERWORTH=0      # 2nd-order low-pass baseline (§1.4.1)
uint8 FILTER_HANN_MEAN=1        # Hann-weighted arithmetic mean (§1.4.2)
uint8 FILTER_BIASED_QMF=2       # biased quadratic mean filter (eq. 1.4)
uint8 FILTER_ACCEL_AIDED=3      # accelerometer-aided filter (§1.4.3, eq. 1.8-1.10)
uint8 FILTER_FUSED=4            # combination of the filters above

std_msgs/Header header          # stamp: acquisition time of the first sample of the batch
uint64 first_sequence           # raw sample sequence number of element 0
float64 sample_rate             # Hz
float64[] mu                    # friction coefficient, dimensionless, mu = F_lat / F_N (eq. 1.1)
float64[] mu_stddev             # 1-sigma uncertainty of mu, dimensionless
float64[] filtered_force        # N, filter output the estimate is computed from
bool[] valid                    # false while the filter warms up, the truck is slow or input is bad
float64[] speed                 # m/s, vehicle speed of each sample (a bad one holds the last good);
                                # schedules the change detector's entering threshold
float64 normal_force            # N, F_N used for mu
uint8 filter_type               # FILTER_* that produced filtered_force

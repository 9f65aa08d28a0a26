# A batch of consecutive friction-wheel samples, acquired at a fixed rate
# (report §1.2.2 and §2.1: load cell and dual-axis MEMS accelerometer at 400 Hz).
# All per-sample arrays have the same length. Batching keeps the 400 Hz stream
# affordable in Python; a consumer counts gaps with first_sequence.

# Sample-quality bits, one uint8 per sample in `flags`. A flagged sample keeps the
# value that was measured (NaN stays NaN) so nothing is hidden; consumers skip it.
uint8 FLAG_SATURATED=1        # an ADC channel was at the end of its range
uint8 FLAG_NON_FINITE=2       # a channel was NaN or infinite
uint8 FLAG_DROPOUT_BEFORE=4   # samples were lost immediately before this one
uint8 FLAG_UNCOMPENSATED=8    # steering compensation could not correct lateral_force (§2.2)
uint8 FLAG_TIME_NOT_INCREASING=16  # the sample time did not advance (recorded data)
uint8 FLAG_SPEED_STALE=32     # the speed source (bus, GNSS) was stale or missing: speed is NaN

std_msgs/Header header              # stamp: acquisition time of the first sample; frame_id: the wheel
uint64 first_sequence               # sequence number of the first sample; +1 per sample, across batches
float64 sample_rate                 # Hz, nominal rate of the samples in this batch
float64[] lateral_force             # N, lateral tire force, positive = mu * F_N (eq. 1.1)
float64[] lateral_acceleration      # m/s^2, wheel lateral acceleration (steering, §2.2)
float64[] vertical_acceleration     # m/s^2, wheel-centre vertical acceleration, positive up (§1.4.3)
float64[] speed                     # m/s, vehicle speed
uint8[] flags                       # per-sample FLAG_* bits, 0 = good
uint32 dropped_samples              # samples lost between the previous batch and this one

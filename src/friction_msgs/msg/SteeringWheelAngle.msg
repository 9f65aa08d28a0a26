# The driver's steering wheel angle from the vehicle bus (SAE J1939-71 SPN 1807 in VDC2,
# PGN 61449), one message per received frame. `angle` is a number only with STATUS_OK.

uint8 STATUS_OK=0
uint8 STATUS_NOT_AVAILABLE=1    # the sender marked the value not available
uint8 STATUS_ERROR=2            # the sender marked the value as an error
uint8 STATUS_OUT_OF_RANGE=3     # a reserved raw value or one beyond the J1939 range

std_msgs/Header header          # stamp: reception time; frame_id: the vehicle frame
float64 angle                   # rad, at the steering wheel, positive counter-clockwise (left); NaN unless STATUS_OK
uint8 status                    # STATUS_*
uint8 source_address            # J1939 source address of the sender (0x0B: brakes system controller)

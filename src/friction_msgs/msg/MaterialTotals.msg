# Material placed so far in the shift, by material, from the treatment record (the sums
# of its finished segments; a restarted logger continues the shift's file).

std_msgs/Header header          # stamp: end of the newest finished segment
string shift                    # shift file name (without .gpkg)
uint64 segments                 # finished segments so far
float64 distance                # m of road driven
float64 treated_length          # m of road driven with the relay ON (lane-miles x 1609.344)
float64 time_on                 # s the relay was ON
float64 total_placed            # lb, all materials
string[] materials              # ApplicationCommand.MATERIAL_*, in the order of `placed`
float64[] placed                # lb of each material

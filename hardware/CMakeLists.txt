# hardware: device back-ends behind interfaces the engine declares.
# The CAN / CANopen / device drivers arrive with the motion issue; libsocketcan
# is already found at the top level.

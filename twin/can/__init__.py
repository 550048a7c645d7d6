"""CAN: the DBC database, nodes that send and check frames, the motor-driver
model, bus selection and a python-can interface that carries frames over Zenoh."""

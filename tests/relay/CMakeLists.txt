# backend/comm/relay.h: the tcpq:// server (s2c lcm relay) on loopback, bridged
# to memq:// in-process, with liblcm's own tcpq client and raw sockets.
s2c_add_test(test_relay SOURCES test_relay.cpp LIBS s2c_comm)

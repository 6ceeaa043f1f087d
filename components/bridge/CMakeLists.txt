# The Foxglove WebSocket bridge: core/ is the protocol without sockets or DDS (JSON control
# messages, Message Data frames, channel table, per-client bounded queues, the derived Foxglove
# channels); component/ is the DDS side and the Boost.Beast server.
add_subdirectory(core)
add_subdirectory(component)

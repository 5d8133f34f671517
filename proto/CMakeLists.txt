# Generated code lives in its own targets: protobuf messages and the DDS envelope type.
protobuf_generate_cpp(MNDQ_PROTO_SRCS MNDQ_PROTO_HDRS mndq.proto)
add_library(mndq_proto STATIC ${MNDQ_PROTO_SRCS} ${MNDQ_PROTO_HDRS})
target_include_directories(mndq_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/..)
target_link_libraries(mndq_proto PUBLIC protobuf::libprotobuf)

idlc_generate(TARGET mndq_envelope_idl FILES envelope.idl)

# Generated protobuf code lives in its own target.
protobuf_generate_cpp(MNDQ_PROTO_SRCS MNDQ_PROTO_HDRS mndq.proto)
add_library(mndq_proto STATIC ${MNDQ_PROTO_SRCS} ${MNDQ_PROTO_HDRS})
target_include_directories(mndq_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/..)
target_link_libraries(mndq_proto PUBLIC protobuf::libprotobuf)

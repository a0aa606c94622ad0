# Generated protobuf code for the wire protocol (wurster.v1).
set(WURSTER_PROTO ${CMAKE_CURRENT_SOURCE_DIR}/wurster/v1/wurster.proto)
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${GEN_DIR}/wurster/v1)
add_custom_command(
  OUTPUT ${GEN_DIR}/wurster/v1/wurster.pb.cc ${GEN_DIR}/wurster/v1/wurster.pb.h
  COMMAND protobuf::protoc --cpp_out=${GEN_DIR} -I ${CMAKE_CURRENT_SOURCE_DIR} ${WURSTER_PROTO}
  DEPENDS ${WURSTER_PROTO} protobuf::protoc
  COMMENT "protoc wurster/v1/wurster.proto")
add_library(wurster_proto STATIC ${GEN_DIR}/wurster/v1/wurster.pb.cc)
# Generated code is not ours to warn about.
target_include_directories(wurster_proto SYSTEM PUBLIC ${GEN_DIR})
target_link_libraries(wurster_proto PUBLIC protobuf::libprotobuf)
set_target_properties(wurster_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

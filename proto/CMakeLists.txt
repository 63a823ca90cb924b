# One schema for everything that crosses the wire or sits in a scene file.
add_library(sph_proto STATIC scene.proto sph.proto)
protobuf_generate(TARGET sph_proto LANGUAGE cpp APPEND_PATH
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(sph_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(sph_proto PUBLIC protobuf::libprotobuf)
# Generated code is not ours to warn about.
target_compile_options(sph_proto PRIVATE -w)

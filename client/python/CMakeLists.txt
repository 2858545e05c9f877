# The Python client: its modules and the stubs protoc generates from proto/ at build time, in one
# package tree under <build>/python (PYTHONPATH=<build>/python, then `import siloflow`). The stubs
# live in siloflow.v1, where the generated code expects its own imports.
find_package(Protobuf REQUIRED)
find_program(SILOFLOW_GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)

set(py_out ${CMAKE_BINARY_DIR}/python)
set(proto_file ${PROJECT_SOURCE_DIR}/proto/siloflow/v1/siloflow.proto)
set(stubs ${py_out}/siloflow/v1/siloflow_pb2.py ${py_out}/siloflow/v1/siloflow_pb2_grpc.py)
add_custom_command(OUTPUT ${stubs} ${py_out}/siloflow/v1/__init__.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${py_out}/siloflow/v1
  COMMAND protobuf::protoc -I${PROJECT_SOURCE_DIR}/proto --python_out=${py_out}
          --grpc_python_out=${py_out}
          --plugin=protoc-gen-grpc_python=${SILOFLOW_GRPC_PYTHON_PLUGIN} ${proto_file}
  COMMAND ${CMAKE_COMMAND} -E touch ${py_out}/siloflow/v1/__init__.py
  DEPENDS ${proto_file}
  COMMENT "Python stubs for siloflow.v1")

set(modules __init__.py client.py units.py _convert.py)
set(copied)
foreach(m ${modules})
  add_custom_command(OUTPUT ${py_out}/siloflow/${m}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/siloflow/${m} ${py_out}/siloflow/${m}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/siloflow/${m})
  list(APPEND copied ${py_out}/siloflow/${m})
endforeach()
# The units grammar: the same file the CLI's parser is built from (client/CMakeLists.txt).
add_custom_command(OUTPUT ${py_out}/siloflow/units.json
  COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/units/units.json ${py_out}/siloflow/units.json
  DEPENDS ${PROJECT_SOURCE_DIR}/units/units.json)
list(APPEND copied ${py_out}/siloflow/units.json)
add_custom_target(siloflow_python ALL DEPENDS ${stubs} ${copied})

# Debian's python3-grpcio and python3-protobuf serve the system interpreter.
install(DIRECTORY ${py_out}/siloflow DESTINATION lib/python3/dist-packages
        FILES_MATCHING PATTERN "*.py" PATTERN "*.json")

# Writes OUTPUT, a C++ file defining kViewerPage (viewer_page.h) as the bytes
# of INPUT, at build time: cmake -DINPUT=... -DOUTPUT=... -P embed_page.cmake
file(READ "${INPUT}" hex HEX)
string(LENGTH "${hex}" length)
math(EXPR bytes "${length} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," body "${hex}")
string(REGEX REPLACE "(0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f])" "\\1\n" body "${body}")
file(WRITE "${OUTPUT}.tmp" "// Generated from tools/viewer/page/index.html by embed_page.cmake; do not edit.\n#include \"viewer_page.h\"\n\nnamespace vdbvox::cli {\n\nnamespace {\nconst unsigned char kBytes[] = {\n${body}0x00};\n} // namespace\n\nconst char* const kViewerPage = reinterpret_cast<const char*>(kBytes);\nconst size_t kViewerPageSize = ${bytes};\n\n} // namespace vdbvox::cli\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")

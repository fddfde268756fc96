# cmake -DIN=file.spv -DOUT=file.cpp -DIDENT=name -P EmbedSpirv.cmake
file(READ "${IN}" hex HEX)
string(LENGTH "${hex}" hex_len)
math(EXPR size "${hex_len} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
string(REGEX REPLACE "(0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,)" "\\1\n" bytes "${bytes}")
file(WRITE "${OUT}" "// Generated from ${IN}\n#include <cstddef>\nalignas(4) extern const unsigned char tl_spv_${IDENT}[] = {\n${bytes}\n};\nextern const std::size_t tl_spv_${IDENT}_size = ${size};\n")

// The whole MCAP library: records, CRC32, Writer, Reader, recover().
#pragma once

#include "singularis/mcap/crc32.hpp"
#include "singularis/mcap/reader.hpp"
#include "singularis/mcap/recover.hpp"
#include "singularis/mcap/types.hpp"
#include "singularis/mcap/writer.hpp"

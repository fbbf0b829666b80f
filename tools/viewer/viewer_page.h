// viewer/viewer_page.h — the viewer's page, compiled into the binary (the
// build turns viewer/page/index.html into viewer_page.cpp): no files are
// served from disk, and the page needs nothing from the network.
#pragma once

#include <cstddef>

namespace vdbvox::cli {

extern const char* const kViewerPage;
extern const size_t kViewerPageSize;

} // namespace vdbvox::cli

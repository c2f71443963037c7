// Anti-cycling tests (being written).
#include <gtest/gtest.h>

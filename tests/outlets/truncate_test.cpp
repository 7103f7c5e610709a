#include <gtest/gtest.h>
#include "outlets/truncate.h"
TEST(Truncate, Placeholder) {}

#pragma once
// Everything of harbour::dds in one include (docs/dds.md).

#include "harbour/dds/entity.hpp"
#include "harbour/dds/error.hpp"
#include "harbour/dds/messages.hpp"
#include "harbour/dds/node.hpp"
#include "harbour/dds/outbox.hpp"
#include "harbour/dds/qos.hpp"
#include "harbour/dds/signals.hpp"
#include "harbour/dds/topic.hpp"
#include "harbour/dds/waitset.hpp"

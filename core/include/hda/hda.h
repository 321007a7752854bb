/* Umbrella header of libhda, the hybrid damping assistant's library. */
#ifndef HDA_HDA_H
#define HDA_HDA_H

#include "hda/error.h"
#include "hda/config.h"
#include "hda/model.h"
#include "hda/analysis.h"
#include "hda/run.h"
#include "hda/sweep.h"
#include "hda/plugin.h"
#include "hda/print.h"
#include "hda/progress.h"
#include "hda/parallel.h"
#include "hda/master.h"
#include "hda/table.h"
#include "hda/identify.h"

#define HDA_VERSION "0.1.0"

#endif

/* run.c — lifetime of a cp_run and event names (see run.h). */
#include "crashpulse/run.h"

#include <stdlib.h>
#include <string.h>

const char *cp_event_str(cp_event_kind kind)
{
    switch (kind) {
    case CP_EV_PEAK_COMPRESSION: return "peak compression";
    case CP_EV_SEPARATION: return "contact force returned to zero (separation)";
    case CP_EV_CRUSH_ZERO: return "crush returned to zero (separation)";
    case CP_EV_STOP: return "came to rest";
    case CP_EV_REVERSE: return "reversed direction";
    case CP_EV_BREAKAWAY: return "broke loose and began to slide";
    case CP_EV_REST_IN_CONTACT: return "both vehicles at rest in contact";
    case CP_EV_SECOND_IMPACT: return "second impact";
    case CP_EV_ALL_AT_REST: return "both vehicles at rest";
    case CP_EV_CREEP_STOP: return "crept slower than the rest speed (sim.rest_speed) and was taken to be at rest";
    }
    return "unknown event";
}

void cp_run_init(cp_run *r)
{
    memset(r, 0, sizeof *r);
}

void cp_run_free(cp_run *r)
{
    cp_history *h = &r->hist;
    free(h->t);
    free(h->x1);
    free(h->v1);
    free(h->a1);
    free(h->x2);
    free(h->v2);
    free(h->a2);
    free(h->delta);
    free(h->ddelta);
    free(h->force);
    memset(r, 0, sizeof *r);
}

/*
 * broken_reasons.h - the reasons the failing test plugins log through the
 * host, shared with the tests that expect to find them in error messages.
 */
#ifndef DCT_BROKEN_REASONS_H
#define DCT_BROKEN_REASONS_H

#define ENTRY_FAILS_REASON "entry_fails: no licence for this machine"
#define INIT_FAILS_REASON "init_fails: cannot open 'clouds/missing.vdb': no such file"

#endif

#ifndef EF_VERSION_H
#define EF_VERSION_H
#define EF_VERSION "0.1.0"
#endif

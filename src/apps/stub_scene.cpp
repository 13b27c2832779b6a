#include "Commands.h"
int posh::apps::sceneCommand(const Args&) { return 0; }

int posh_stub() { return 0; }

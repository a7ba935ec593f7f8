zeroField Su;
zeroField Sp;
zeroField divU;

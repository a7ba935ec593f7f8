// Sources of the phase-fraction equation,
//     ddt(alpha1) + div(phi alpha1) = Su + (Sp + divU) alpha1
#ifdef GRANULAR_DILATANCY

// granular: D(alpha1)/Dt = alpha1 alpha2 s, split so that Sp <= 0 keeps alpha1
// bounded (the compressibleInterFoam way); divU is the flux's own divergence
volScalarField::Internal Sp
(
    IOobject("Sp", runTime.timeName(), mesh),
    mesh,
    dimensionedScalar(dimless/dimTime, Zero)
);

volScalarField::Internal Su
(
    IOobject("Su", runTime.timeName(), mesh),
    mesh,
    dimensionedScalar(dimless/dimTime, Zero)
);

{
    // alpha1 s, the dilatation
    const scalarField& a1s = dilatancy.dilatation().primitiveField();

    forAll(a1s, celli)
    {
        const scalar a1 = alpha1[celli];
        const scalar dgdt = (1 - a1)*a1s[celli];

        if (dgdt > 0)
        {
            Sp[celli] -= dgdt/max(1 - a1, 1e-4);
            Su[celli] += dgdt/max(1 - a1, 1e-4);
        }
        else if (dgdt < 0)
        {
            Sp[celli] += dgdt/max(a1, 1e-4);
        }
    }
}

volScalarField::Internal divU(fvc::div(phiCN()));

#else

zeroField Su;
zeroField Sp;
zeroField divU;

#endif

// Sources of the phase-fraction equation,
//     ddt(alpha1) + div(phi alpha1) = Su + (Sp + divU) alpha1
#ifdef GRANULAR_DILATANCY

// granular: D(alpha1)/Dt = alpha1 alpha2 s, split so that Sp <= 0 keeps alpha1
// bounded (the compressibleInterFoam way); divU is the dilatation the pressure
// equation imposes (where interFoam assumes 0), so that phi_grad = 0 is
// interFoam's alpha equation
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
    // s in the bulk, 0 elsewhere
    const scalarField& s = dilatancy.dilatation().primitiveField();

    forAll(s, celli)
    {
        const scalar a1 = alpha1[celli];
        const scalar dgdt = a1*(1 - a1)*s[celli];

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

const volScalarField::Internal& divU = dilatancy.dilatation()();

#else

zeroField Su;
zeroField Sp;
zeroField divU;

#endif

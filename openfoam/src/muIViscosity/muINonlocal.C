/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2026 pysilo developers
-------------------------------------------------------------------------------
License
    This file is part of pysilo, built on OpenFOAM.

    This is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    It is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

\*---------------------------------------------------------------------------*/

#include "muINonlocal.H"
#include "addToRunTimeSelectionTable.H"
#include "surfaceFields.H"
#include "fvm.H"
#include "fvc.H"
#include "midPoint.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace viscosityModels
{
    defineTypeNameAndDebug(muINonlocal, 0);

    addToRunTimeSelectionTable
    (
        viscosityModel,
        muINonlocal,
        dictionary
    );
}
}


// * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * * //

void Foam::viscosityModels::muINonlocal::readNonlocalCoeffs()
{
    A_ = muICoeffs_.get<scalar>("A");
    xiMin_ = dimensionedScalar
    (
        "xi_min", dimLength, muICoeffs_.getOrDefault<scalar>("xi_min", 1e-3)
    );
    alphaName_ = muICoeffs_.getOrDefault<word>("alpha", "alpha.granular");
    continuationStart_ = muICoeffs_.getOrDefault<scalar>("continuationStart", 0);
    continuationTime_ = muICoeffs_.getOrDefault<scalar>("continuationTime", 0);

    const word form(muICoeffs_.getOrDefault<word>("localFluidity", "rate"));
    if (form != "rate" && form != "stress")
    {
        FatalIOErrorInFunction(muICoeffs_)
            << "muINonlocal: localFluidity " << form
            << " is unknown; allowed: rate, stress" << exit(FatalIOError);
    }
    stressLocal_ = (form == "stress");

    if (A_ < 0 || xiMin_.value() <= 0 || continuationTime_ < 0)
    {
        FatalIOErrorInFunction(muICoeffs_)
            << "muINonlocal needs A >= 0, xi_min > 0 and continuationTime"
            << " >= 0; got A " << A_ << ", xi_min " << xiMin_.value()
            << ", continuationTime " << continuationTime_
            << exit(FatalIOError);
    }
}


Foam::scalar Foam::viscosityModels::muINonlocal::amplitude() const
{
    if (continuationTime_ <= 0)
    {
        return A_;
    }
    const scalar t = U_.mesh().time().value();
    return A_*min(max((t - continuationStart_)/continuationTime_, 0), 1);
}


void Foam::viscosityModels::muINonlocal::localFluidity
(
    const volScalarField& gammaDot,
    const volScalarField& pPlus,
    volScalarField& gLocal,
    volScalarField& k
) const
{
    const scalar mus = law_.mus();
    const scalar dmu = law_.dmu();
    const dimensionedScalar Ad2(sqr(amplitude()*law_.d()));
    const dimensionedScalar kMax(1/sqr(xiMin_));

    if (!stressLocal_)
    {
        // gLocal is the rate form's already; k = dmu I/(I_0 A^2 d^2),
        // written without dividing by p+
        const volScalarField shear(gammaDot*law_.d());
        k = dmu*shear
           /max
            (
                law_.I0()*Ad2*sqrt(pPlus/law_.rhos()),
                dmu*shear/kMax
            );
        return;
    }

    // The stress ratio of the stress just balanced: the viscosity U was
    // solved with (g is solved once per change of U) times the shear rate
    // it made, held below muSigmaMax without dividing by p+ = 0 (where the
    // grains are free)
    const dimensionedScalar muSigmaMax("muSigmaMax", dimless, mus + dmu*(1 - 1e-2));
    const volScalarField stress(nu_*rho_*gammaDot);
    const dimensionedScalar pSmall("pSmall", dimPressure, VSMALL);
    const volScalarField muSigma
    (
        stress/max(max(pPlus, stress/muSigmaMax), pSmall)
    );
    const volScalarField excess(muSigma - mus);
    const volScalarField room(mus + dmu - muSigma);

    gLocal =
        sqrt(pPlus/law_.rhos())/law_.d()
       *law_.I0()*max(excess, dimensionedScalar(dimless, Zero))
       /(room*max(muSigma, dimensionedScalar("muSmall", dimless, mus + SMALL)));

    // (A is 0 at the start of a continuation: k is then the cap)
    k = min
    (
        dmu*mag(excess)/max(Ad2*room, dimensionedScalar("AdSmall", dimArea, VSMALL)),
        kMax
    );
}


void Foam::viscosityModels::muINonlocal::correctFluidity
(
    const volScalarField& gammaDot,
    const volScalarField& pPlus
)
{
    if (amplitude() == 0 && !stressLocal_)
    {
        // Local: the boundary conditions have nothing to act on, and the
        // walls' faces keep their local viscosity too
        g_ == gammaDot/law_.mu(gammaDot, pPlus);
        return;
    }

    // The fluidity follows the velocity: the viscosity is corrected after
    // every MULES corrector as well, but g is solved again only once U has
    // changed (once per outer corrector)
    if (U_.eventNo() == UEvent_)
    {
        return;
    }

    const volScalarField gRate(gammaDot/law_.mu(gammaDot, pPlus));

    const fvMesh& mesh = U_.mesh();
    const volScalarField& alpha =
        mesh.lookupObject<volScalarField>(alphaName_);

    const volScalarField granular(pos0(alpha - 0.5));

    // A face carries fluidity only between two granular cells
    const surfaceScalarField granularFaces
    (
        pos(midPoint<scalar>(mesh).interpolate(granular) - 0.75)
    );

    const dimensionedScalar kMax(1/sqr(xiMin_));
    volScalarField gLocal("fluidityLocal", gRate);
    volScalarField k
    (
        IOobject("fluidityK", mesh.time().timeName(), mesh),
        mesh,
        dimensionedScalar(dimless/dimArea, Zero)
    );
    localFluidity(gammaDot, pPlus, gLocal, k);

    // the air keeps the rate form's local viscosity, as in muI
    const volScalarField coeff(granular*k + (scalar(1) - granular)*kMax);
    const volScalarField source(granular*gLocal + (scalar(1) - granular)*gRate);

    fvScalarMatrix gEqn
    (
        fvm::Sp(coeff, g_)
      - fvm::laplacian(granularFaces, g_, "laplacian(fluidity)")
     ==
        coeff*source
    );

    gEqn.solve();
    UEvent_ = U_.eventNo();

    if (debug && mesh.time().writeTime())
    {
        gLocal.write();
        k.write();
    }
}


Foam::tmp<Foam::volScalarField> Foam::viscosityModels::muINonlocal::eta
(
    const volScalarField& gammaDot,
    const volScalarField& pPlus
)
{
    correctFluidity(gammaDot, pPlus);

    // p+/g wherever that is below eta_max, without dividing by g -> 0
    return pPlus/max(g_, pPlus/etaMax_ + dimensionedScalar("gSmall", g_.dimensions(), VSMALL));
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::viscosityModels::muINonlocal::muINonlocal
(
    const word& name,
    const dictionary& viscosityProperties,
    const volVectorField& U,
    const surfaceScalarField& phi
)
:
    muI(name, viscosityProperties, U, phi, typeName + "Coeffs"),
    A_(0),
    xiMin_("xi_min", dimLength, 1e-3),
    continuationStart_(0),
    continuationTime_(0),
    stressLocal_(false),
    UEvent_(-1),
    alphaName_("alpha.granular"),
    g_
    (
        IOobject
        (
            "fluidity",
            U.time().timeName(),
            U.db(),
            IOobject::MUST_READ,
            IOobject::AUTO_WRITE
        ),
        U.mesh()
    )
{
    readNonlocalCoeffs();
    correct();
}


// * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * * //

bool Foam::viscosityModels::muINonlocal::read
(
    const dictionary& viscosityProperties
)
{
    muI::read(viscosityProperties);
    readNonlocalCoeffs();

    return true;
}


// ************************************************************************* //
